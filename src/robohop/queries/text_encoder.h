// Open-vocabulary text side of map queries (RoboHop, "Querying the Map with
// Open Vocabulary"): an interface for a CLIP text encoder, so this module
// needs no libtorch. A libtorch CLIP encoder implements it in `models`.
#pragma once

#include <string>
#include <vector>

#include "robohop/core/matrix.h"

namespace robohop {

class TextEncoder {
 public:
  virtual ~TextEncoder();

  // One row per text, in order; rows l2-normalized; Dim() columns, which must
  // equal the map's CLIP dimension (map.clip->cols()) to be compared with it.
  virtual Matrix Encode(const std::vector<std::string>& texts) = 0;

  // Width of the embeddings Encode returns.
  virtual int Dim() const = 0;
};

}  // namespace robohop
