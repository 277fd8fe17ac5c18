// Black-body colour: CIE 1931 xy of the Planckian locus by the cubic-spline fit of Kim et al.
// (2002, "Design of advanced color temperature control system for HDTV applications"; also
// US patent 7,024,034), converted through XYZ to linear sRGB (IEC 61966-2-1 D65 matrix).
#include "color_temperature.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sss {
namespace {
constexpr double kMinKelvin = 1667.0;  // the fit's published range
constexpr double kMaxKelvin = 25000.0;
}  // namespace

glm::dvec2 planckianLocusXy(double kelvin) {
  if (!std::isfinite(kelvin)) throw std::invalid_argument("colour temperature must be finite");
  // Outside the fitted range the cubics diverge from the locus quickly; clamping gives the
  // nearest valid colour, which is what a light preset slider wants.
  const double t = std::clamp(kelvin, kMinKelvin, kMaxKelvin);
  const double it = 1.0 / t, it2 = it * it, it3 = it2 * it;

  // x as a cubic in 1/T (the fit works in 10^3/T, 10^6/T^2, 10^9/T^3 units).
  const double x = t <= 4000.0
                       ? -0.2661239e9 * it3 - 0.2343589e6 * it2 + 0.8776956e3 * it + 0.179910
                       : -3.0258469e9 * it3 + 2.1070379e6 * it2 + 0.2226347e3 * it + 0.240390;
  const double x2 = x * x, x3 = x2 * x;
  // y as a cubic in x, in three pieces.
  double y;
  if (t <= 2222.0) {
    y = -1.1063814 * x3 - 1.34811020 * x2 + 2.18555832 * x - 0.20219683;
  } else if (t <= 4000.0) {
    y = -0.9549476 * x3 - 1.37418593 * x2 + 2.09137015 * x - 0.16748867;
  } else {
    y = 3.0817580 * x3 - 5.87338670 * x2 + 3.75112997 * x - 0.37001483;
  }
  return {x, y};
}

glm::vec3 colorTemperatureToLinearRgb(double kelvin) {
  const glm::dvec2 xy = planckianLocusXy(kelvin);
  // xyY with Y = 1 to XYZ; the overall brightness is normalised away below anyway.
  const double X = xy.x / xy.y;
  const double Y = 1.0;
  const double Z = (1.0 - xy.x - xy.y) / xy.y;
  // XYZ -> linear sRGB (IEC 61966-2-1, D65 white).
  glm::dvec3 rgb(3.2406 * X - 1.5372 * Y - 0.4986 * Z, -0.9689 * X + 1.8758 * Y + 0.0415 * Z,
                 0.0557 * X - 0.2040 * Y + 1.0570 * Z);
  // Low temperatures lie outside the sRGB gamut (negative blue): clip to the gamut boundary.
  rgb = glm::max(rgb, glm::dvec3(0.0));
  const double peak = std::max({rgb.r, rgb.g, rgb.b});
  // Unreachable for the locus, but keep a defined colour rather than dividing by zero.
  if (!(peak > 0.0)) return glm::vec3(1.0f);
  return glm::vec3(rgb / peak);
}

}  // namespace sss
