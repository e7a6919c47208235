#include "robohop/sessions/merged_demo.h"

#include <utility>

#include "robohop/sessions/merge.h"
#include "robohop/simulation/demo_sequence.h"

namespace robohop::sessions {

MergedDemo MakeMergedDemo() {
  MergedDemo d;
  simulation::DemoSequenceOptions demo;
  demo.frames = 8;
  d.images = simulation::RenderDemoSequence(demo);
  d.build.processing_width = d.images.front().cols;
  std::vector<MergeInput> inputs;
  inputs.push_back({BuildMapFromImages({d.images.begin(), d.images.begin() + 5}, d.build), "a.db"});
  inputs.push_back({BuildMapFromImages({d.images.begin() + 3, d.images.end()}, d.build), "b.db"});
  d.map = MergeMaps(std::move(inputs), MergeOptions{}).map;
  return d;
}

}  // namespace robohop::sessions
