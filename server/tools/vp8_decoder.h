// A VP8 decoder (libvpx) for sss-load --fidelity, the tests and the video benchmark: they see the
// stream sssd sends by decoding it themselves, as the browser's WebCodecs would.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

struct vpx_codec_ctx;

namespace sss::bench {

struct DecodedPicture {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> y;       // luma, width x height
  std::vector<uint8_t> rgba;    // BT.601 limited range back to RGB (what a browser shows)
};

class Vp8Decoder {
 public:
  Vp8Decoder();
  ~Vp8Decoder();
  Vp8Decoder(const Vp8Decoder&) = delete;
  Vp8Decoder& operator=(const Vp8Decoder&) = delete;

  // One access unit; false (with error()) when libvpx refuses it or outputs no picture.
  bool decode(std::span<const uint8_t> unit, DecodedPicture& out);
  const std::string& error() const { return error_; }

 private:
  std::unique_ptr<vpx_codec_ctx> ctx_;
  std::string error_;
};

}  // namespace sss::bench
