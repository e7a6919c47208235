// Strong integer identifiers. FrameId and NodeId are distinct types, so a
// frame index can never be passed where a node index is expected.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>

namespace robohop {

template <class Tag>
struct StrongId {
  using ValueType = std::uint32_t;
  static constexpr ValueType kInvalidValue = std::numeric_limits<ValueType>::max();

  ValueType value = kInvalidValue;

  constexpr StrongId() = default;
  constexpr explicit StrongId(ValueType v) : value(v) {}
  constexpr bool valid() const { return value != kInvalidValue; }
  constexpr auto operator<=>(const StrongId&) const = default;
};

struct FrameIdTag {};
struct NodeIdTag {};

// Index of a frame (image) in a map, 0-based, in the order the images were added.
using FrameId = StrongId<FrameIdTag>;
// Index of a node (segment) in a map, 0-based; nodes are stored frame by frame.
using NodeId = StrongId<NodeIdTag>;

}  // namespace robohop

template <class Tag>
struct std::hash<robohop::StrongId<Tag>> {
  std::size_t operator()(const robohop::StrongId<Tag>& id) const noexcept {
    return std::hash<std::uint32_t>{}(id.value);
  }
};
