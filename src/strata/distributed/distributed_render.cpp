#include "strata/distributed/distributed_render.h"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <deque>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "strata/distributed/mpi.h"

namespace strata {

namespace {

// Rank → 0: the last batch's results (none at first), and a request for the next.
constexpr int kRequestTag = 1;
// 0 → rank: a batch (target, seconds left, tiles with their state); or the render is done.
constexpr int kWorkTag = 2;
constexpr int kDoneTag = 3;

static_assert(std::is_trivially_copyable_v<PixelStats> && std::is_trivially_copyable_v<TileCounts>);

struct Writer {
  std::vector<char> bytes;
  template <class T>
  void put(const T& v) {
    const size_t at = bytes.size();
    bytes.resize(at + sizeof v);
    std::memcpy(bytes.data() + at, &v, sizeof v);
  }
};
struct Reader {
  const std::vector<char>& bytes;
  size_t at = 0;
  template <class T>
  T get() {
    if (at + sizeof(T) > bytes.size())
      throw std::runtime_error("a truncated message between ranks");
    T v;
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
};

void putTile(Writer& w, const Film& film, const Tile& t) {
  for (int y = t.y0; y < t.y1; ++y)
    for (int x = t.x0; x < t.x1; ++x) w.put(film.at(x, y));
}
void getTile(Reader& r, Film& film, const Tile& t) {
  for (int y = t.y0; y < t.y1; ++y)
    for (int x = t.x0; x < t.x1; ++x) film.at(x, y) = r.get<PixelStats>();
}

void addCounts(TileCounts& sum, const TileCounts& c) {
  sum.samples += c.samples, sum.rays += c.rays, sum.shadowRays += c.shadowRays;
  sum.dropped += c.dropped;
  sum.firstDroppedKey = std::min(sum.firstDroppedKey, c.firstDroppedKey);
}

struct Threads {
  int count;
  tbb::global_control allow;
  tbb::task_arena arena;
  explicit Threads(int requested)
      : count(requested > 0 ? requested : tbb::info::default_concurrency()),
        allow(tbb::global_control::max_allowed_parallelism, count),
        arena(count) {}
};

// Renders tiles[indices] up to `target` in parallel, each tile only if mayStart() (checked before
// it begins); returns which were rendered and their counts.
std::vector<char> renderBatch(const TileRenderer& renderer, const std::vector<Tile>& tiles,
                              const std::vector<uint32_t>& indices, uint64_t target, Film& film,
                              Threads& threads, const std::function<bool()>& mayStart,
                              TileCounts& counts) {
  std::vector<char> rendered(indices.size(), 0);
  std::vector<TileCounts> perTile(indices.size());
  threads.arena.execute([&] {
    tbb::parallel_for(size_t(0), indices.size(), [&](size_t i) {
      if (!mayStart()) return;
      perTile[i] = renderer.render(tiles[indices[i]], target, film);
      rendered[i] = 1;
    });
  });
  for (const TileCounts& c : perTile) addCounts(counts, c);
  return rendered;
}

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

RenderStats renderAcrossRanks(const RenderScene& scene, Film& film, SampleRange range,
                              const RenderControl& options, RenderProgress* progress) {
  const TileRenderer renderer(scene, range);
  const std::vector<Tile> tiles = filmTiles(film.width(), film.height());
  const int ranks = mpi::size();
  const int spp = int(range.end - range.begin);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return secondsSince(start); };
  Threads threads(options.threads);
  const double budget = options.timeBudgetSeconds;
  std::atomic<bool> budgetSpent{false};
  bool remoteStop = false;
  auto stopRequested = [&] { return remoteStop || (options.stop && options.stop->load()); };
  // Checked before a batch is handed out and before each of rank 0's own tiles.
  auto mayStart = [&] {
    if (stopRequested() || budgetSpent) return false;
    if (budget > 0 && secondsSince(start) >= budget) budgetSpent = true;
    return !budgetSpent;
  };
  // Rank 0's own tiles run on its threads: the same test without writing the flag from them.
  auto tileMayStart = [&] {
    return !stopRequested() && !budgetSpent && !(budget > 0 && secondsSince(start) >= budget);
  };

  TileCounts counts;
  std::vector<int> workerThreads(size_t(ranks), 1);
  // The tiles out at each rank, and the ranks whose request waits for the next pass (or the end).
  std::vector<std::vector<uint32_t>> batchOf(static_cast<size_t>(ranks));
  std::vector<int> idle;
  // A rank's results: its tiles' state back into the film.
  auto apply = [&](const mpi::Message& m) {
    Reader r{m.bytes};
    workerThreads[size_t(m.from)] = int(r.get<uint32_t>());
    if (r.get<uint8_t>()) remoteStop = true;
    const TileCounts c = r.get<TileCounts>();
    addCounts(counts, c);
    if (progress) progress->samplesDone += c.samples;
    const uint32_t n = r.get<uint32_t>();
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t index = r.get<uint32_t>();
      if (r.get<uint8_t>()) getTile(r, film, tiles.at(index));
    }
    batchOf[size_t(m.from)].clear();
  };

  RenderStats stats;
  stats.threads = threads.count;
  runPasses(
      film, spp, options, progress, elapsed, stopRequested, budgetSpent,
      [&](uint64_t target) {
        std::deque<uint32_t> queue;
        for (uint32_t i = 0; i < tiles.size(); ++i) queue.push_back(i);
        int outstanding = 0;
        // Guided batches: a share of what is left, at least one tile per thread of the rank.
        auto assign = [&](int rank) {
          if (queue.empty() || !mayStart()) {
            idle.push_back(rank);
            return;
          }
          const size_t n = std::min(queue.size(), std::max(size_t(workerThreads[size_t(rank)]),
                                                           queue.size() / (2 * ranks)));
          Writer w;
          w.put(target);
          w.put(budget > 0 ? budget - secondsSince(start) : -1.0);
          w.put(uint32_t(n));
          for (size_t i = 0; i < n; ++i) {
            const uint32_t index = queue.front();
            queue.pop_front();
            batchOf[size_t(rank)].push_back(index);
            w.put(index);
            putTile(w, film, tiles[index]);
          }
          mpi::send(rank, kWorkTag, w.bytes);
          ++outstanding;
        };
        std::vector<int> waiting;
        waiting.swap(idle);
        for (int rank : waiting) assign(rank);
        for (;;) {
          while (std::optional<mpi::Message> m = mpi::poll()) {
            if (!batchOf[size_t(m->from)].empty()) --outstanding;
            apply(*m);
            assign(m->from);
          }
          if (!queue.empty() && mayStart()) {
            std::vector<uint32_t> mine;
            while (!queue.empty() && mine.size() < size_t(threads.count)) {
              mine.push_back(queue.front());
              queue.pop_front();
            }
            TileCounts local;
            renderBatch(renderer, tiles, mine, target, film, threads, tileMayStart, local);
            addCounts(counts, local);
            if (progress) progress->samplesDone += local.samples;
          } else if (outstanding == 0) {
            break;
          } else {
            std::this_thread::sleep_for(std::chrono::microseconds(200));
          }
        }
      },
      stats);
  // Every rank is told the render is done, once its request is in (a rank rank 0 never needed
  // may still be loading the scene).
  for (int rank = 1; rank < ranks; ++rank) {
    if (std::find(idle.begin(), idle.end(), rank) == idle.end()) apply(mpi::receive(rank));
    mpi::send(rank, kDoneTag, {});
  }
  stats.samples = counts.samples;
  stats.rays = counts.rays;
  stats.shadowRays = counts.shadowRays;
  stats.droppedSamples = counts.dropped;
  if (counts.dropped > 0) {
    const uint64_t pixels = uint64_t(film.width()) * film.height();
    stats.firstDroppedPixel = counts.firstDroppedKey % pixels;
    stats.firstDroppedSample = counts.firstDroppedKey / pixels;
  }
  stats.seconds = secondsSince(start);
  return stats;
}

bool serveRenderAcrossRanks(const RenderScene& scene, SampleRange range,
                            const RenderControl& options) {
  const TileRenderer renderer(scene, range);
  const Settings& s = scene.settings();
  Film film(s.width, s.height);
  const std::vector<Tile> tiles = filmTiles(s.width, s.height);
  Threads threads(options.threads);
  auto stopped = [&] { return options.stop && options.stop->load(); };
  Writer result;
  result.put(uint32_t(threads.count));
  result.put(uint8_t(0));
  result.put(TileCounts{});
  result.put(uint32_t(0));
  for (;;) {
    mpi::send(0, kRequestTag, result.bytes);
    const mpi::Message m = mpi::receive(0);
    if (m.tag == kDoneTag) return stopped();
    Reader r{m.bytes};
    const uint64_t target = r.get<uint64_t>();
    const double secondsLeft = r.get<double>();
    const auto received = std::chrono::steady_clock::now();
    std::vector<uint32_t> indices(r.get<uint32_t>());
    for (uint32_t& index : indices) {
      index = r.get<uint32_t>();
      getTile(r, film, tiles.at(index));
    }
    auto mayStart = [&] {
      return !stopped() && !(secondsLeft >= 0 && secondsSince(received) >= secondsLeft);
    };
    TileCounts counts;
    const std::vector<char> rendered =
        renderBatch(renderer, tiles, indices, target, film, threads, mayStart, counts);
    result = Writer{};
    result.put(uint32_t(threads.count));
    result.put(uint8_t(stopped()));
    result.put(counts);
    result.put(uint32_t(indices.size()));
    for (size_t i = 0; i < indices.size(); ++i) {
      result.put(indices[i]);
      result.put(uint8_t(rendered[i]));
      if (rendered[i]) putTile(result, film, tiles[indices[i]]);
    }
  }
}

}  // namespace strata
