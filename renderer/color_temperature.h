// Colour of a black body at a temperature, for the light's colour presets.
#pragma once

#include <glm/glm.hpp>

namespace sss {

// CIE 1931 xy chromaticity of the Planckian locus (Kim et al. 2002 cubic spline fit,
// valid 1667..25000 K).
glm::dvec2 planckianLocusXy(double kelvin);
// Linear-sRGB colour of that chromaticity, scaled so the largest channel is 1.
glm::vec3 colorTemperatureToLinearRgb(double kelvin);

}  // namespace sss
