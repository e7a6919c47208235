// A heatmap figure of a small grid of values (e.g. Recall@1 per layer count
// and inter-edge threshold, the paper's node-level localization figure):
// cells coloured by a colormap with their values printed, tick labels on
// both axes, axis titles, a title and a colour bar. CV_8UC3 BGR, white
// background; write it with WritePng (draw.h).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop {

struct HeatmapOptions {
  std::string title;                // above the grid ("" for none)
  std::string x_label;              // below the x ticks ("" for none)
  std::string y_label;              // left of the y ticks, rotated ("" for none)
  std::vector<std::string> x_ticks; // one per column, or empty for 0, 1, ...
  std::vector<std::string> y_ticks; // one per row (row 0 on top), or empty
  // Colour range: values are clamped to [vmin, vmax]; vmin < vmax. When
  // auto_range, the finite data's min and max are used instead (a constant
  // grid gets the range [v - 0.5, v + 0.5]).
  double vmin = 0.0;
  double vmax = 1.0;
  bool auto_range = false;
  int decimals = 3;      // digits printed in each cell, [0, 6]
  int cell_width = 96;   // pixels, [24, 1024]
  int cell_height = 56;  // pixels, [16, 1024]

  // Returns false and names the field at fault.
  bool IsValid(std::string* error) const;
};

// values[r][c] is drawn in row r (from the top), column c. All rows have the
// same, non-zero length; non-finite values are drawn as gray "n/a" cells.
// Colours: viridis from vmin (dark blue) to vmax (yellow). Throws
// robohop::Error on an empty or ragged grid, tick lists of the wrong length
// or invalid options. O(rows * cols * cell area).
cv::Mat DrawHeatmap(const std::vector<std::vector<double>>& values, const HeatmapOptions& options);

}  // namespace robohop
