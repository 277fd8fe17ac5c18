// The named views of sss-converge: a parameter patch on the defaults each, and the regions
// whose crops show what changes there (outline, shadow edge, the six-Gaussian lattice).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sss::bench {

struct CropRegion {
  std::string name;
  double centreX = 0.5, centreY = 0.5;  // fractions of the frame's width and height
};

struct ConvergeView {
  std::string name;
  std::string patch;        // JSON merge patch on the default parameters
  std::string description;  // what the view is for
  std::vector<CropRegion> crops;
};

const std::vector<ConvergeView>& convergeViews();
std::optional<ConvergeView> findConvergeView(std::string_view name);
std::string convergeViewNames();  // "default, closeup, ..." for messages

}  // namespace sss::bench
