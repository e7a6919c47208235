#include "robohop/visualization/heatmap.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"

namespace robohop {
namespace {

// Pixels within `tol` (per channel) of `bgr`, and their mean position.
struct Blob {
  int count = 0;
  cv::Point2d mean;
};
Blob Find(const cv::Mat& img, cv::Vec3b bgr, int tol = 6) {
  Blob b;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - bgr[0]) <= tol && std::abs(p[1] - bgr[1]) <= tol && std::abs(p[2] - bgr[2]) <= tol) {
        ++b.count;
        b.mean += cv::Point2d(x, y);
      }
    }
  if (b.count) b.mean /= b.count;
  return b;
}

cv::Vec3b ViridisEnd(int i) {
  cv::Mat ramp(1, 1, CV_8U, cv::Scalar(i)), c;
  cv::applyColorMap(ramp, c, cv::COLORMAP_VIRIDIS);
  return c.at<cv::Vec3b>(0, 0);
}

TEST(Heatmap, ColumnsLeftToRightRowsTopToBottom) {
  HeatmapOptions o;
  o.title = "title";
  o.x_label = "threshold";
  o.y_label = "layers";
  o.x_ticks = {"none", "0.9"};
  o.y_ticks = {"0", "1"};
  // Low values in column 0 of row 0, high in column 1 of row 1.
  const cv::Mat img = DrawHeatmap({{0.0, 0.5}, {0.5, 1.0}}, o);
  ASSERT_EQ(img.type(), CV_8UC3);
  EXPECT_GE(img.cols, 2 * o.cell_width);
  EXPECT_GE(img.rows, 2 * o.cell_height);
  const Blob low = Find(img, ViridisEnd(0)), high = Find(img, ViridisEnd(255));
  const int cell = o.cell_width * o.cell_height;
  // Most of each cell is its colour (the printed value covers a little);
  // the colour bar adds a few rows of each end colour.
  EXPECT_GT(low.count, cell / 2);
  EXPECT_GT(high.count, cell / 2);
  EXPECT_LT(low.count, 2 * cell);
  EXPECT_LT(low.mean.x, high.mean.x);
  EXPECT_LT(low.mean.y, high.mean.y);
}

TEST(Heatmap, ValuesArePrintedAndClamped) {
  HeatmapOptions o;
  // A lone cell: text pixels inside it differ from the fill colour.
  const cv::Mat one = DrawHeatmap({{2.0}}, o);  // clamped to vmax: yellow
  const Blob high = Find(one, ViridisEnd(255));
  EXPECT_GT(high.count, o.cell_width * o.cell_height / 2);
  EXPECT_LT(high.count, o.cell_width * o.cell_height + 2 * o.cell_height);
  // Dark text on the yellow cell.
  EXPECT_GT(Find(one, cv::Vec3b(15, 15, 15), 40).count, 20);
}

TEST(Heatmap, NonFiniteCellIsGrayAndAutoRange) {
  HeatmapOptions o;
  o.auto_range = true;
  const cv::Mat img = DrawHeatmap({{0.2, NAN, 0.4}}, o);
  EXPECT_GT(Find(img, cv::Vec3b(190, 190, 190), 1).count, o.cell_width * o.cell_height / 2);
  // 0.2 and 0.4 are the ends of the auto range.
  EXPECT_GT(Find(img, ViridisEnd(0)).count, o.cell_width * o.cell_height / 2);
  EXPECT_GT(Find(img, ViridisEnd(255)).count, o.cell_width * o.cell_height / 2);
}

TEST(Heatmap, BadInputThrows) {
  HeatmapOptions o;
  EXPECT_THROW(DrawHeatmap({}, o), Error);
  EXPECT_THROW(DrawHeatmap({{}}, o), Error);
  EXPECT_THROW(DrawHeatmap({{1, 2}, {3}}, o), Error);
  o.x_ticks = {"a"};
  EXPECT_THROW(DrawHeatmap({{1, 2}}, o), Error);
  o.x_ticks = {};
  o.vmin = 1;
  o.vmax = 0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("vmin"), std::string::npos);
  EXPECT_THROW(DrawHeatmap({{1}}, o), Error);
}

}  // namespace
}  // namespace robohop
