// The built-in classical segment describer ("classical-v1"), exposed with
// its tuning knobs for tools/tune_classical.cc and tests; map building uses
// the defaults through CreateDescriber({.method = DescriberMethod::kClassical}).
//
// Per segment, four blocks, each l2-normalized, weighted and concatenated,
// then the whole l2-normalized (so a dot product is a weighted sum of the
// blocks' cosines):
//  1. texture: dense SIFT-like descriptors (orientation_bins orientations x
//     4x4 cells of cell_size pixels, from per-pixel gradient orientation
//     channels summed over cells with box filters) on a grid of stride
//     grid_stride, each RootSIFT-normalized (l1, then sqrt), average-pooled
//     over the grid points inside the mask;
//  2. context: the same at a coarser cell size (context_cell_size), whose
//     4x4-cell patch (128 px by default) reaches well beyond the segment, so
//     the descriptor also says what surrounds it;
//  3. colour: a soft (trilinear) joint CIELab histogram of the mask's pixels
//     (sampled on the same grid from the grid_stride-box-averaged image),
//     square-rooted (Hellinger); a, b are binned over 128 +- colour_ab_range
//     (natural scenes are weakly saturated);
//  4. geometry: Gaussian-bump encodings of the normalized centroid (x, y)
//     and of the log area fraction, so that dot products act as an RBF
//     kernel on position and size; a weak prior for the same place.
// Sizes are in pixels of the image given, tuned for 320x180 inputs; the
// defaults were tuned with tools/tune_classical.cc (segment Recall@1 on
// Gardens Point day_right vs day_left). Dimension 424 by default.
//
// "classical-illum-v1" (DescriberOptions.method "classical-illum", issue 14)
// is the same descriptor with the colour histogram taken from the image
// after NormalizePhotometry (photometric.h), so that exposure, colour casts
// and gamma leave it (nearly) unchanged; the texture blocks are already
// invariant to a gain per patch. Chosen on synthetic changes of day_right
// frames 0-99 only (README, "Under synthetic illumination changes").
#pragma once

#include <string>

#include "robohop/description/describer.h"
#include "robohop/description/photometric.h"

namespace robohop {

struct ClassicalDescriberOptions {
  int orientation_bins = 8;     // gradient orientation bins over 360 deg, [4, 16]
  int cell_size = 8;            // SIFT cell side, pixels, [2, 16]
  int context_cell_size = 32;   // second, coarser SIFT scale (context around the
                                // grid point), pixels; 0 = none, else [2, 32]
  float context_weight = 1.3f;  // weight of the context-scale texture block, >= 0
  int grid_stride = 2;          // dense grid step, pixels, [1, 8]
  float gradient_sigma = 0.7f;  // Gaussian pre-smoothing before gradients, px, >= 0
  float contrast_floor = 0.f;   // l1 norm floor of a dense descriptor, in gradient
                                // magnitude summed over a patch of cell_size 4
                                // (scaled by patch area for other sizes), >= 0
  int colour_l_bins = 4;        // Lab histogram bins along L, [1, 16]
  int colour_ab_bins = 6;       // bins along each of a and b, [1, 16]
  float colour_ab_range = 24.f;  // a, b histogram half-range around 128 (8-bit Lab), > 0
  int geometry_bins = 8;        // Gaussian bumps per geometry coordinate, [2, 32]
  float geometry_bump_sigma = 0.1f;  // bump width in normalized units, > 0
  float texture_weight = 1.0f;   // block weights, >= 0, not all zero
  float colour_weight = 0.7f;
  float geometry_weight = 0.25f;
  // Colour from the photometrically normalised image (NormalizePhotometry:
  // exposure, white balance and gamma undone), for robustness to
  // illumination; the texture blocks, normalised per grid point, are
  // computed from the image as given. Off in "classical-v1", on in
  // "classical-illum-v1".
  bool normalize_photometry = false;
  PhotometricNormalizationOptions photometry;

  bool IsValid(std::string* error) const;
  // Descriptor dimension these options give.
  int Dim() const;
};

// The options of the illumination-robust variant (DescriberOptions.method
// "classical-illum"): the defaults with normalize_photometry on.
ClassicalDescriberOptions IlluminationRobustClassicalOptions();

// Name() is "classical-v1" for the default options, "classical-illum-v1"
// for IlluminationRobustClassicalOptions(), and either name + "+<hash>" for
// other options (by normalize_photometry). Not thread-safe (reuses scratch buffers): one per thread.
// Throws robohop::Error when the options are invalid.
std::unique_ptr<Describer> CreateClassicalDescriber(const ClassicalDescriberOptions& options);

}  // namespace robohop
