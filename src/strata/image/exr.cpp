// OpenEXR behind one file. Layout: channels R, G, B (float32, linear) and, when present, the layer
// "variance" (variance.R/G/B: the variance of each pixel's mean, i.e. its squared standard error)
// and, for partial renders (`--sample-range`), "count" (uint32: the samples in each pixel's mean).
// strata's metadata (every setting, spp reached, seconds, …) goes into typed attributes
// "strata:KEY": int, float or string.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <fstream>

#include "strata/core/atomic_file.h"
#include "strata/core/error.h"
#include "strata/image/image.h"
#include "strata/textures/texture.h"

namespace strata {

namespace {
constexpr const char* kChannels[3] = {"R", "G", "B"};
constexpr const char* kVarianceChannels[3] = {"variance.R", "variance.G", "variance.B"};
constexpr const char* kMetadataPrefix = "strata:";
constexpr const char* kCountChannel = "count";

void insertCountSlice(Imf::FrameBuffer& fb, const uint32_t* base, int width) {
  fb.insert(kCountChannel,
            Imf::Slice(Imf::UINT, (char*)base, sizeof(uint32_t), sizeof(uint32_t) * size_t(width)));
}

void insertSlices(Imf::FrameBuffer& fb, const char* const names[3], const float* base, int width) {
  const size_t xStride = 3 * sizeof(float), yStride = xStride * size_t(width);
  for (int c = 0; c < 3; ++c)
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(base + c), xStride, yStride));
}
// An EXR file held in memory (textures come through the scene's FileSource, not from disk).
class MemoryStream : public Imf::IStream {
 public:
  MemoryStream(std::span<const unsigned char> bytes, const std::string& name)
      : Imf::IStream(name.c_str()), bytes_(bytes) {}
  bool read(char c[], int n) override {
    if (n < 0 || uint64_t(n) > bytes_.size() - position_)
      throw std::runtime_error("unexpected end of file");
    std::memcpy(c, bytes_.data() + position_, size_t(n));
    position_ += uint64_t(n);
    return position_ < bytes_.size();
  }
  uint64_t tellg() override { return position_; }
  void seekg(uint64_t pos) override { position_ = std::min<uint64_t>(pos, bytes_.size()); }

 private:
  std::span<const unsigned char> bytes_;
  uint64_t position_ = 0;
};
}  // namespace

void writeExr(const Image& image, const std::string& path) {
  writeAtomically(path, [&](const std::string& temp) {
    try {
      Imf::Header header(image.width, image.height);
      // Run-length encoding, lossless: on renders it keeps ~93 % of ZIP's saving (a 512² EXR at 4
      // or 64 spp: 5.75 MB against ZIP's 5.66 and 6.15 raw) and is ~10× faster to write (0.02–0.07
      // s against ZIP's 0.23–0.38 s), time that came on top of a --time-budget (README, issue 23).
      header.compression() = Imf::RLE_COMPRESSION;
      for (const char* name : kChannels) header.channels().insert(name, Imf::Channel(Imf::FLOAT));
      const bool withVariance = !image.variance.empty();
      if (withVariance)
        for (const char* name : kVarianceChannels)
          header.channels().insert(name, Imf::Channel(Imf::FLOAT));
      if (!image.count.empty()) header.channels().insert(kCountChannel, Imf::Channel(Imf::UINT));
      for (const auto& [key, value] : image.metadata) {
        const std::string name = kMetadataPrefix + key;
        if (const int* i = std::get_if<int>(&value)) header.insert(name, Imf::IntAttribute(*i));
        if (const float* f = std::get_if<float>(&value))
          header.insert(name, Imf::FloatAttribute(*f));
        if (const auto* s = std::get_if<std::string>(&value))
          header.insert(name, Imf::StringAttribute(*s));
      }

      Imf::FrameBuffer fb;
      insertSlices(fb, kChannels, image.rgb.data(), image.width);
      if (withVariance) insertSlices(fb, kVarianceChannels, image.variance.data(), image.width);
      if (!image.count.empty()) insertCountSlice(fb, image.count.data(), image.width);
      // strata opens the file, so that a failure names the OS's reason and not the temporary
      // name (OpenEXR's message would).
      auto failed = [&] {
        return InputError(path, "", std::string("cannot write EXR (") + std::strerror(errno) + ")");
      };
      std::ofstream stream(temp, std::ios::binary);
      if (!stream) throw failed();
      {
        Imf::StdOFStream out(stream, path.c_str());
        Imf::OutputFile file(out, header);
        file.setFrameBuffer(fb);
        file.writePixels(image.height);
      }  // the file's destructor writes the line offsets
      stream.close();
      if (!stream) throw failed();
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(path, "", std::string("cannot write EXR: ") + e.what());
    }
  });
}

Image readExr(const std::string& path) {
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    Image image;
    image.width = dw.max.x - dw.min.x + 1;
    image.height = dw.max.y - dw.min.y + 1;
    image.rgb.assign(size_t(image.width) * image.height * 3, 0.0f);
    const bool withVariance = file.header().channels().findChannel(kVarianceChannels[0]) != nullptr;
    if (withVariance) image.variance.assign(image.rgb.size(), 0.0f);
    const Imf::Channel* count = file.header().channels().findChannel(kCountChannel);
    if (count && count->type == Imf::UINT)
      image.count.assign(size_t(image.width) * image.height, 0);

    // The frame buffer is addressed in data-window coordinates, hence the shifted base pointer.
    const ptrdiff_t shift = (ptrdiff_t(dw.min.y) * image.width + dw.min.x) * 3;
    Imf::FrameBuffer fb;
    insertSlices(fb, kChannels, image.rgb.data() - shift, image.width);
    if (withVariance)
      insertSlices(fb, kVarianceChannels, image.variance.data() - shift, image.width);
    if (!image.count.empty()) insertCountSlice(fb, image.count.data() - shift / 3, image.width);
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);

    for (auto it = file.header().begin(); it != file.header().end(); ++it) {
      const std::string name = it.name();
      if (name.rfind(kMetadataPrefix, 0) != 0) continue;
      const std::string key = name.substr(std::string(kMetadataPrefix).size());
      const Imf::Attribute& a = it.attribute();
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a))
        image.metadata[key] = s->value();
      if (const auto* i = dynamic_cast<const Imf::IntAttribute*>(&a))
        image.metadata[key] = i->value();
      if (const auto* f = dynamic_cast<const Imf::FloatAttribute*>(&a))
        image.metadata[key] = f->value();
    }
    return image;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, "", std::string("cannot read EXR: ") + e.what());
  }
}

// R, G, B and A as floats (a missing channel reads as 0, a missing A as 1).
TextureImage decodeExrImage(std::span<const unsigned char> bytes, const std::string& name) {
  try {
    MemoryStream stream(bytes, name);
    Imf::InputFile file(stream);
    const Imath::Box2i dw = file.header().dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w * h > kMaxTextureTexels)
      throw InputError(name, "",
                       "EXR of " + std::to_string(w) + " x " + std::to_string(h) +
                           " texels is beyond the limit of " + std::to_string(kMaxTextureTexels));
    TextureImage out{int(w), int(h), std::vector<Rgba>(size_t(w * h))};
    static_assert(sizeof(Rgba) == 4 * sizeof(float));
    char* base = reinterpret_cast<char*>(out.texels.data()) -
                 (ptrdiff_t(dw.min.y) * w + dw.min.x) * ptrdiff_t(sizeof(Rgba));
    Imf::FrameBuffer fb;
    const char* names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), sizeof(Rgba),
                                     sizeof(Rgba) * size_t(w), 1, 1, c == 3 ? 1.0 : 0.0));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return out;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(name, "", std::string("cannot read EXR: ") + e.what());
  }
}

}  // namespace strata
