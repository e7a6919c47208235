// Fuzzes the map loader with arbitrary bytes as the SQLite map file: whole
// loads, graph-only loads, and validation of what loads.
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_input.h"
#include "robohop/storage/map_store.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = robohop::fuzz::WriteInput(data, size, ".db");
  robohop::fuzz::ExpectOnlyRobohopErrors([&] {
    const robohop::TopologicalMap graph = robohop::LoadMap(path, {.masks = false, .vectors = false});
    graph.Validate();
    const robohop::TopologicalMap map = robohop::LoadMap(path);
    map.Validate();
    if (map.NumNodes() != graph.NumNodes()) __builtin_trap();
  });
  // A failed load may leave SQLite's side files; the next input starts clean.
  std::remove((path + "-journal").c_str());
  std::remove((path + "-wal").c_str());
  std::remove((path + ".lock").c_str());
  return 0;
}
