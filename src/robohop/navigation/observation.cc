#include "robohop/navigation/observation.h"

#include "robohop/localization/localizer.h"

namespace robohop::navigation {

Observation MakeObservation(FrameObservation frame, const GraphOptions& graph, int layers) {
  Observation obs;
  obs.image_size = cv::Size(frame.frame.width, frame.frame.height);
  if (obs.image_size.area() == 0 && !frame.image.empty()) obs.image_size = frame.image.size();
  if (layers > 0 && !frame.segments.empty()) {
    std::vector<FrameObservation> one;
    one.push_back(std::move(frame));
    one.back().image.release();
    obs.aggregated = AggregateQueries(one, graph, /*sequence=*/false, layers);
    obs.segments = std::move(one.back().segments);
    obs.descriptors = std::move(one.back().descriptors);
  } else {
    obs.segments = std::move(frame.segments);
    obs.descriptors = std::move(frame.descriptors);
  }
  return obs;
}

double NormalizedOffset(const Segment& segment, cv::Size image_size) {
  const double half = std::max(1, image_size.width) / 2.0;
  return (segment.centroid_x - half) / half;
}

double AreaFraction(const Segment& segment, cv::Size image_size) {
  return static_cast<double>(segment.area) / std::max(1, image_size.area());
}

}  // namespace robohop::navigation
