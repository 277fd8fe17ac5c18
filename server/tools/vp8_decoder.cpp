#include "vp8_decoder.h"

#include <algorithm>

#include <vpx/vp8dx.h>
#include <vpx/vpx_decoder.h>

namespace sss::bench {

Vp8Decoder::Vp8Decoder() : ctx_(std::make_unique<vpx_codec_ctx_t>()) {
  vpx_codec_dec_cfg_t cfg{};
  cfg.threads = 1;
  if (vpx_codec_dec_init(ctx_.get(), vpx_codec_vp8_dx(), &cfg, 0) != VPX_CODEC_OK)
    error_ = "vpx_codec_dec_init failed";
}

Vp8Decoder::~Vp8Decoder() { vpx_codec_destroy(ctx_.get()); }

bool Vp8Decoder::decode(std::span<const uint8_t> unit, DecodedPicture& out) {
  if (vpx_codec_decode(ctx_.get(), unit.data(), static_cast<unsigned>(unit.size()), nullptr, 0) !=
      VPX_CODEC_OK) {
    error_ = std::string("vpx_codec_decode: ") + vpx_codec_error(ctx_.get());
    return false;
  }
  vpx_codec_iter_t iter = nullptr;
  const vpx_image_t* img = vpx_codec_get_frame(ctx_.get(), &iter);
  if (!img) {
    error_ = "no picture out of the decoder";
    return false;
  }
  out.width = img->d_w;
  out.height = img->d_h;
  out.y.resize(size_t(out.width) * out.height);
  out.rgba.resize(size_t(out.width) * out.height * 4);
  auto clamp = [](int v) { return uint8_t(std::clamp(v, 0, 255)); };
  for (uint32_t row = 0; row < out.height; ++row) {
    const uint8_t* y = img->planes[VPX_PLANE_Y] + size_t(row) * img->stride[VPX_PLANE_Y];
    const uint8_t* u = img->planes[VPX_PLANE_U] + size_t(row / 2) * img->stride[VPX_PLANE_U];
    const uint8_t* v = img->planes[VPX_PLANE_V] + size_t(row / 2) * img->stride[VPX_PLANE_V];
    uint8_t* rgba = out.rgba.data() + size_t(row) * out.width * 4;
    std::copy(y, y + out.width, out.y.data() + size_t(row) * out.width);
    for (uint32_t x = 0; x < out.width; ++x) {
      const int c = 298 * (y[x] - 16), d = u[x / 2] - 128, e = v[x / 2] - 128;
      rgba[4 * x + 0] = clamp((c + 409 * e + 128) >> 8);
      rgba[4 * x + 1] = clamp((c - 100 * d - 208 * e + 128) >> 8);
      rgba[4 * x + 2] = clamp((c + 516 * d + 128) >> 8);
      rgba[4 * x + 3] = 255;
    }
  }
  return true;
}

}  // namespace sss::bench
