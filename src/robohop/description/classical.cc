#include "robohop/description/classical.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"

namespace robohop {
namespace {

constexpr int kCells = 4;  // SIFT: 4x4 cells

std::string Signature(const ClassicalDescriberOptions& o) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%d %d %d %g %d %g %g %d %d %g %d %g %g %g %g",
                o.orientation_bins, o.cell_size, o.context_cell_size, o.context_weight,
                o.grid_stride, o.gradient_sigma, o.contrast_floor, o.colour_l_bins,
                o.colour_ab_bins, o.colour_ab_range, o.geometry_bins, o.geometry_bump_sigma,
                o.texture_weight, o.colour_weight, o.geometry_weight);
  std::string signature = buf;
  if (o.normalize_photometry) {
    const PhotometricNormalizationOptions& p = o.photometry;
    std::snprintf(buf, sizeof buf, " photometry %g %g %g %g %g", p.low_percentile, p.high_percentile,
                  p.target_median, p.target_log_spread, p.dark_offset);
    signature += buf;
  }
  return signature;
}

// Soft assignment of a coordinate t (in bin units, bin centres at 0..n-1) to
// two neighbouring bins, clamped at the ends.
inline void Soft(float t, int n, int* i0, int* i1, float* w1) {
  t = std::clamp(t, 0.f, static_cast<float>(n - 1));
  *i0 = std::min(static_cast<int>(t), n - 1);
  *i1 = std::min(*i0 + 1, n - 1);
  *w1 = t - static_cast<float>(*i0);
}

class ClassicalDescriber : public Describer {
 public:
  explicit ClassicalDescriber(const ClassicalDescriberOptions& o) : o_(o) {
    scale_dim_ = o.orientation_bins * kCells * kCells;
    scales_ = o.context_cell_size > 0 ? 2 : 1;
    texture_dim_ = scale_dim_ * scales_;
    colour_dim_ = o.colour_l_bins * o.colour_ab_bins * o.colour_ab_bins;
    geometry_dim_ = 3 * o.geometry_bins;
    name_ = o.normalize_photometry ? "classical-illum-v1" : "classical-v1";
    const std::string signature = Signature(o);
    if (signature != Signature(o.normalize_photometry ? IlluminationRobustClassicalOptions()
                                                      : ClassicalDescriberOptions{})) {
      std::uint32_t h = 2166136261u;  // FNV-1a
      for (char c : signature) h = (h ^ static_cast<std::uint8_t>(c)) * 16777619u;
      char hex[16];
      std::snprintf(hex, sizeof hex, "%08x", h);
      name_ += std::string("+") + hex;
    }
  }

  int Dim() const override { return texture_dim_ + colour_dim_ + geometry_dim_; }
  std::string Name() const override { return name_; }

  Matrix Describe(const cv::Mat& image, const std::vector<Segment>& segments,
                  const std::string& image_path) override {
    Require(!image.empty() && image.depth() == CV_8U &&
                (image.channels() == 3 || image.channels() == 1),
            "classical describer: image '" + image_path + "' must be a non-empty 8-bit BGR image");
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const RleMask& m = segments[i].mask;
      Require(m.height == image.rows && m.width == image.cols,
              "classical describer: segment " + std::to_string(i) + " of '" + image_path +
                  "' has a " + std::to_string(m.height) + "x" + std::to_string(m.width) +
                  " mask but the image is " + std::to_string(image.rows) + "x" +
                  std::to_string(image.cols));
    }
    cv::Mat bgr = image;
    if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    // The texture blocks are RootSIFT, normalised per grid point already;
    // only the colour block needs the image's photometry normalised.
    const cv::Mat colour = o_.normalize_photometry ? NormalizePhotometry(bgr, o_.photometry) : bgr;
    SetUpGrid(bgr.rows, bgr.cols);
    ComputeTexture(bgr);
    ComputeColour(colour);
    Matrix out(static_cast<Eigen::Index>(segments.size()), Dim());
    for (std::size_t i = 0; i < segments.size(); ++i) DescribeOne(segments[i], out.row(i));
    return out;
  }

 private:
  void SetUpGrid(int h, int w) {
    const int s = o_.grid_stride;
    h_ = h;
    w_ = w;
    gh_ = (h + s - 1) / s;
    gw_ = (w + s - 1) / s;
    row_of_.assign(h, -1);
    col_of_.assign(w, -1);
    for (int i = 0; i < gh_; ++i) row_of_[std::min(i * s + s / 2, h - 1)] = i;
    for (int j = 0; j < gw_; ++j) col_of_[std::min(j * s + s / 2, w - 1)] = j;
  }

  // Dense RootSIFT-like descriptors at every grid point, into texture_.
  void ComputeTexture(const cv::Mat& bgr) {
    cv::cvtColor(bgr, grey8_, cv::COLOR_BGR2GRAY);
    grey8_.convertTo(grey_, CV_32F);
    if (o_.gradient_sigma > 0)
      cv::GaussianBlur(grey_, grey_, cv::Size(0, 0), o_.gradient_sigma, o_.gradient_sigma);
    cv::Sobel(grey_, gx_, CV_32F, 1, 0, 1);
    cv::Sobel(grey_, gy_, CV_32F, 0, 1, 1);
    cv::cartToPolar(gx_, gy_, mag_, ang_, false);
    const int nb = o_.orientation_bins;
    channels_.resize(nb);
    for (auto& c : channels_) c.create(h_, w_, CV_32F), c.setTo(0);
    const float scale = nb / (2.f * std::numbers::pi_v<float>);
    std::vector<float*> rows(nb);
    for (int y = 0; y < h_; ++y) {
      const float* m = mag_.ptr<float>(y);
      const float* a = ang_.ptr<float>(y);
      for (int b = 0; b < nb; ++b) rows[b] = channels_[b].ptr<float>(y);
      for (int x = 0; x < w_; ++x) {
        const float t = a[x] * scale;
        int b0 = static_cast<int>(t);
        const float f = t - static_cast<float>(b0);
        b0 %= nb;
        rows[b0][x] += m[x] * (1.f - f);
        rows[(b0 + 1) % nb][x] += m[x] * f;
      }
    }
    texture_.assign(static_cast<std::size_t>(gh_) * gw_ * texture_dim_, 0.f);
    DenseSift(o_.cell_size, 0);
    if (scales_ > 1) DenseSift(o_.context_cell_size, scale_dim_);
  }

  // RootSIFT at every grid point from cells of side c, written at `offset`
  // within each grid point's texture vector.
  void DenseSift(int c, int offset) {
    const int nb = o_.orientation_bins;
    cells_.resize(nb);
    for (int b = 0; b < nb; ++b)
      cv::boxFilter(channels_[b], cells_[b], CV_32F, cv::Size(c, c), cv::Point(-1, -1), false,
                    cv::BORDER_CONSTANT);
    cv::merge(cells_, interleaved_);  // one pixel's nb cell sums are contiguous
    std::array<int, kCells> off;
    for (int i = 0; i < kCells; ++i)
      off[i] = static_cast<int>(std::lround((i - (kCells - 1) / 2.0) * c));
    const int td = scale_dim_;
    // Contrast floor is per pixel of the patch: scale with its area.
    const float floor = o_.contrast_floor * static_cast<float>(c * c) / 16.f;
    for (int gi = 0; gi < gh_; ++gi) {
      const int y = std::min(gi * o_.grid_stride + o_.grid_stride / 2, h_ - 1);
      for (int gj = 0; gj < gw_; ++gj) {
        const int x = std::min(gj * o_.grid_stride + o_.grid_stride / 2, w_ - 1);
        float* d = &texture_[(static_cast<std::size_t>(gi) * gw_ + gj) * texture_dim_ + offset];
        for (int cy = 0; cy < kCells; ++cy) {
          const int yy = y + off[cy];
          if (yy < 0 || yy >= h_) continue;
          const float* src_row = interleaved_.ptr<float>(yy);
          for (int cx = 0; cx < kCells; ++cx) {
            const int xx = x + off[cx];
            if (xx < 0 || xx >= w_) continue;
            std::memcpy(d + (cy * kCells + cx) * nb, src_row + static_cast<std::size_t>(xx) * nb,
                        sizeof(float) * nb);
          }
        }
        Eigen::Map<Eigen::ArrayXf> v(d, td);
        v = v.max(0.f);  // box sums may round below 0
        const float norm = std::max(v.sum(), floor);
        if (norm <= 0.f) continue;
        v = (v * (1.f / norm)).sqrt();
      }
    }
  }

  // Soft Lab bins of every grid point, into colour_ (8 index/weight pairs).
  void ComputeColour(const cv::Mat& bgr) {
    cv::resize(bgr, small_, cv::Size(gw_, gh_), 0, 0, cv::INTER_AREA);
    cv::cvtColor(small_, lab_, cv::COLOR_BGR2Lab);
    const int nl = o_.colour_l_bins, nab = o_.colour_ab_bins;
    colour_.resize(static_cast<std::size_t>(gh_) * gw_);
    for (int gi = 0; gi < gh_; ++gi) {
      const std::uint8_t* p = lab_.ptr<std::uint8_t>(gi);
      for (int gj = 0; gj < gw_; ++gj, p += 3) {
        int l0, l1, a0, a1, b0, b1;
        float wl, wa, wb;
        Soft(p[0] / 255.f * nl - 0.5f, nl, &l0, &l1, &wl);
        const float ra = (p[1] - 128.f) / o_.colour_ab_range * 0.5f + 0.5f;
        const float rb = (p[2] - 128.f) / o_.colour_ab_range * 0.5f + 0.5f;
        Soft(ra * nab - 0.5f, nab, &a0, &a1, &wa);
        Soft(rb * nab - 0.5f, nab, &b0, &b1, &wb);
        auto& bins = colour_[static_cast<std::size_t>(gi) * gw_ + gj];
        int k = 0;
        for (int il = 0; il < 2; ++il)
          for (int ia = 0; ia < 2; ++ia)
            for (int ib = 0; ib < 2; ++ib, ++k) {
              const int l = il ? l1 : l0, a = ia ? a1 : a0, b = ib ? b1 : b0;
              bins[k].index = (l * nab + a) * nab + b;
              bins[k].weight = (il ? wl : 1 - wl) * (ia ? wa : 1 - wa) * (ib ? wb : 1 - wb);
            }
      }
    }
  }

  void AddGridPoint(int gi, int gj, float* tex, float* col) const {
    const std::size_t g = static_cast<std::size_t>(gi) * gw_ + gj;
    const float* d = &texture_[g * texture_dim_];
    for (int k = 0; k < texture_dim_; ++k) tex[k] += d[k];
    for (const auto& bin : colour_[g]) col[bin.index] += bin.weight;
  }

  template <typename Row>
  void DescribeOne(const Segment& seg, Row row) {
    row.setZero();
    float* tex = row.data();
    float* col = tex + texture_dim_;
    float* geo = col + colour_dim_;
    int count = 0;
    std::int64_t pos = 0;
    bool on = false;
    for (std::uint32_t run : seg.mask.counts) {
      if (on) {
        for (std::int64_t p = pos, end = pos + run; p < end;) {
          const int x = static_cast<int>(p / h_);
          const int y0 = static_cast<int>(p % h_);
          const int y1 = static_cast<int>(std::min<std::int64_t>(end - static_cast<std::int64_t>(x) * h_, h_));
          const int gj = col_of_[x];
          if (gj >= 0) {
            for (int y = y0; y < y1; ++y) {
              if (row_of_[y] < 0) continue;
              AddGridPoint(row_of_[y], gj, tex, col);
              ++count;
            }
          }
          p = static_cast<std::int64_t>(x) * h_ + y1;
        }
      }
      pos += run;
      on = !on;
    }
    if (count == 0) {  // a segment smaller than the grid: take the nearest point
      const int gi = std::clamp(static_cast<int>(seg.centroid_y) / o_.grid_stride, 0, gh_ - 1);
      const int gj = std::clamp(static_cast<int>(seg.centroid_x) / o_.grid_stride, 0, gw_ - 1);
      AddGridPoint(gi, gj, tex, col);
    }
    auto normalize = [](float* v, int n, float weight) {
      double ss = 0;
      for (int k = 0; k < n; ++k) ss += static_cast<double>(v[k]) * v[k];
      const float s = ss > 1e-24 ? weight / static_cast<float>(std::sqrt(ss)) : 0.f;
      for (int k = 0; k < n; ++k) v[k] *= s;
    };
    for (int k = 0; k < colour_dim_; ++k) col[k] = std::sqrt(col[k]);  // Hellinger
    // Geometry: centroid x, y in [0, 1]; log10 area fraction mapped [-3, 0] -> [0, 1].
    const double area_frac = std::max<double>(seg.area, 1) / (static_cast<double>(h_) * w_);
    const float u[3] = {(seg.centroid_x + 0.5f) / w_, (seg.centroid_y + 0.5f) / h_,
                        static_cast<float>(std::clamp((std::log10(area_frac) + 3.0) / 3.0, 0.0, 1.0))};
    const int nbump = o_.geometry_bins;
    const float inv2s2 = 1.f / (2.f * o_.geometry_bump_sigma * o_.geometry_bump_sigma);
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < nbump; ++i) {
        const float d = u[c] - (i + 0.5f) / nbump;
        geo[c * nbump + i] = std::exp(-d * d * inv2s2);
      }
    normalize(tex, scale_dim_, o_.texture_weight);
    if (scales_ > 1) normalize(tex + scale_dim_, scale_dim_, o_.context_weight);
    normalize(col, colour_dim_, o_.colour_weight);
    normalize(geo, geometry_dim_, o_.geometry_weight);
    normalize(tex, Dim(), 1.f);
  }

  struct Bin {
    int index;
    float weight;
  };

  ClassicalDescriberOptions o_;
  int scale_dim_ = 0, scales_ = 1;  // texture: scales_ blocks of scale_dim_
  int texture_dim_ = 0, colour_dim_ = 0, geometry_dim_ = 0;
  std::string name_;
  int h_ = 0, w_ = 0, gh_ = 0, gw_ = 0;
  std::vector<int> row_of_, col_of_;  // pixel row/column -> grid index or -1
  cv::Mat grey8_, grey_, gx_, gy_, mag_, ang_, small_, lab_;
  std::vector<cv::Mat> channels_, cells_;
  cv::Mat interleaved_;  // cells_ merged, CV_32FC(orientation_bins)
  std::vector<float> texture_;  // grid points x texture_dim_
  std::vector<std::array<Bin, 8>> colour_;
};

}  // namespace

bool ClassicalDescriberOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "ClassicalDescriberOptions." + m;
    return false;
  };
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!in(orientation_bins, 4, 16)) return fail("orientation_bins must be in [4, 16]");
  if (!in(cell_size, 2, 16)) return fail("cell_size must be in [2, 16]");
  if (!(context_cell_size == 0 || in(context_cell_size, 2, 32)))
    return fail("context_cell_size must be 0 or in [2, 32]");
  if (!(context_weight >= 0 && std::isfinite(context_weight)))
    return fail("context_weight must be >= 0");
  if (!in(grid_stride, 1, 8)) return fail("grid_stride must be in [1, 8]");
  if (!(gradient_sigma >= 0 && gradient_sigma < 100)) return fail("gradient_sigma must be >= 0");
  if (!(contrast_floor >= 0 && std::isfinite(contrast_floor)))
    return fail("contrast_floor must be >= 0");
  if (!in(colour_l_bins, 1, 16)) return fail("colour_l_bins must be in [1, 16]");
  if (!in(colour_ab_bins, 1, 16)) return fail("colour_ab_bins must be in [1, 16]");
  if (!(colour_ab_range > 0 && colour_ab_range <= 128)) return fail("colour_ab_range must be in (0, 128]");
  if (!in(geometry_bins, 2, 32)) return fail("geometry_bins must be in [2, 32]");
  if (!(geometry_bump_sigma > 0 && std::isfinite(geometry_bump_sigma)))
    return fail("geometry_bump_sigma must be > 0");
  for (const auto& [name, w] : {std::pair{"texture_weight", texture_weight},
                                std::pair{"colour_weight", colour_weight},
                                std::pair{"geometry_weight", geometry_weight}})
    if (!(w >= 0 && std::isfinite(w))) return fail(std::string(name) + " must be >= 0");
  if (texture_weight + (context_cell_size > 0 ? context_weight : 0.f) + colour_weight +
          geometry_weight <= 0)
    return fail("texture_weight, colour_weight, geometry_weight must not all be zero");
  std::string sub;
  if (normalize_photometry && !photometry.IsValid(&sub)) {
    if (error) *error = "ClassicalDescriberOptions.photometry: " + sub;
    return false;
  }
  return true;
}

int ClassicalDescriberOptions::Dim() const {
  return orientation_bins * kCells * kCells * (context_cell_size > 0 ? 2 : 1) + colour_l_bins * colour_ab_bins * colour_ab_bins +
         3 * geometry_bins;
}

ClassicalDescriberOptions IlluminationRobustClassicalOptions() {
  ClassicalDescriberOptions o;
  o.normalize_photometry = true;
  return o;
}

std::unique_ptr<Describer> CreateClassicalDescriber(const ClassicalDescriberOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  return std::make_unique<ClassicalDescriber>(options);
}

}  // namespace robohop
