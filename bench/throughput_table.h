// The table `make bench` ends with (issue 12): each preset's ray rate as a fraction of what raw
// Embree queries reach on the same scene in the same run, and the 2-thread speed-up of a render
// against that of a trivially parallel loop. A Google Benchmark reporter: it prints the usual
// console lines and keeps, per benchmark, every repetition's wall time and counters; the table
// uses their medians (`make bench` runs 5 repetitions in random interleaved order, so the machine's
// drift spreads over every case instead of favouring those run first). The thread scaling comes
// from BM_ThreadScaling's per-round medians (bench_rays.cpp says why rounds).
//
// The raw limit of a pass is the rate at which its own mix of ray kinds would run as raw queries:
// n / (n_primary / R_primary + n_bounce / R_bounce + n_shadow / R_shadow), each R measured by the
// BM_Embree* cases on ray lists. The reference pass is also given against the diffuse-bounce rate
// alone, as the issue states its target.
#pragma once

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace strata {

inline double medianOf(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

class ThroughputTable : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.iterations == 0) continue;
      std::string name = run.run_name.function_name;
      if (!run.run_name.args.empty()) name += "/" + run.run_name.args;
      Sample& s = samples_[name];
      s.seconds.push_back(run.real_accumulated_time / double(run.iterations));
      for (const auto& [counter, value] : run.counters) s.counters[counter].push_back(value);
    }
  }

  void print(std::ostream& out) const {
    const double primary = rate("BM_EmbreePrimaryRays"),
                 bounce = rate("BM_EmbreeDiffuseBounceRays"), shadow = rate("BM_EmbreeShadowRays");
    out << "\n## Throughput against the raw ray rate (Cornell box 256², 1 spp, 1 thread; medians "
           "of "
        << repetitions() << ")\n\n"
        << "| case | M rays/s | M samples/s | raw limit, M rays/s | ratio | target |\n"
        << "|---|---|---|---|---|---|\n";
    auto row = [&](const std::string& label, const std::string& pass, double limit,
                   const std::string& limitLabel) {
      if (!has(pass) || !(limit > 0)) return;
      const double r = rate(pass);
      out << fmt::format("| {} | {:.2f} | {:.3f} | {:.2f} ({}) | {:.2f} | ≥ 0.8 |\n", label,
                         r * 1e-6, rate(pass, "samples") * 1e-6, limit * 1e-6, limitLabel,
                         r / limit);
    };
    const std::string reference = "BM_PresetPass/reference";
    row("`reference` pass", reference, bounce, "diffuse bounces");
    row("bare reference loop (the floor, bench_rays.cpp)", "BM_BareReferenceLoop", bounce,
        "diffuse bounces");
    for (const std::string& pass :
         {reference, std::string("BM_PresetPass/bsdf"), std::string("BM_PresetPass/nee")})
      row(fmt::format("`{}` pass", pass.substr(pass.find('/') + 1)), pass,
          mixLimit(pass, primary, bounce, shadow), "its mix of ray kinds");
    row("`mis` pass", "BM_PresetPass/mis", mixLimit("BM_PresetPass/mis", primary, bounce, shadow),
        "its mix of ray kinds");

    const std::string scaling = "BM_ThreadScaling";
    if (!has(scaling)) return;
    const double pass = counter(scaling, "pass1_ms") / counter(scaling, "pass2_ms");
    const double loop = counter(scaling, "loop1_ms") / counter(scaling, "loop2_ms");
    out << "\n## Thread scaling (wall time; medians over rounds, then repetitions)\n\n"
        << "| case | 1 thread | 2 threads | speed-up |\n|---|---|---|---|\n"
        << fmt::format("| `mis` render, 256², 4 spp | {:.1f} ms | {:.1f} ms | {:.3f} |\n",
                       counter(scaling, "pass1_ms"), counter(scaling, "pass2_ms"), pass)
        << fmt::format(
               "| trivially parallel loop (as many bounce rays) | {:.1f} ms | {:.1f} ms | "
               "{:.3f} |\n",
               counter(scaling, "loop1_ms"), counter(scaling, "loop2_ms"), loop)
        << fmt::format(
               "\nThe render's speed-up is {:.3f} of the loop's, the median of the rounds' ratios "
               "(lowest and highest round {:.3f} and {:.3f}, medians over repetitions; target: "
               "within 5 %, ≥ 0.95).\n",
               counter(scaling, "ratio"), counter(scaling, "ratio_min"),
               counter(scaling, "ratio_max"));
  }

 private:
  struct Sample {
    std::vector<double> seconds;  // wall time per iteration, one per repetition
    std::map<std::string, std::vector<double>> counters;
  };

  bool has(const std::string& name) const { return samples_.count(name) > 0; }
  double counter(const std::string& name, const std::string& which) const {
    const auto& counters = samples_.at(name).counters;
    const auto it = counters.find(which);
    return it == counters.end() ? 0 : medianOf(it->second);
  }
  // Median over repetitions of (counter per iteration / wall time per iteration).
  double rate(const std::string& name, const std::string& which = "rays") const {
    if (!has(name)) return 0;
    const Sample& s = samples_.at(name);
    const auto it = s.counters.find(which);
    if (it == s.counters.end()) return 0;
    std::vector<double> rates;
    for (size_t k = 0; k < s.seconds.size() && k < it->second.size(); ++k)
      rates.push_back(it->second[k] / s.seconds[k]);
    return medianOf(rates);
  }
  double mixLimit(const std::string& pass, double primary, double bounce, double shadow) const {
    if (!has(pass) || !(primary > 0 && bounce > 0 && shadow > 0)) return 0;
    const double n = counter(pass, "rays"), p = counter(pass, "primary"),
                 s = counter(pass, "shadow");
    return n / (p / primary + (n - p - s) / bounce + s / shadow);
  }
  size_t repetitions() const {
    size_t most = 0;
    for (const auto& [name, s] : samples_) most = std::max(most, s.seconds.size());
    return most;
  }

  std::map<std::string, Sample> samples_;
};

}  // namespace strata
