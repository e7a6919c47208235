// robohop export: a map file as GraphML, an edge list or NumPy .npz.
#include <filesystem>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/export/export.h"
#include "robohop/storage/map_store.h"

namespace robohop::cli {

Json RunExport(const ExportCommand& c) {
  Require(!c.output.empty(), "--output: a file path is required");
  const ExportFormat format =
      c.format.empty() ? ExportFormatFromPath(c.output) : ParseExportFormat(c.format);
  const TopologicalMap map = LoadMap(c.map);
  ExportMap(map, format, c.output);
  Json out;
  out["map"] = c.map;
  out["output"] = c.output;
  out["format"] = ExportFormatName(format);
  out["nodes"] = map.NumNodes();
  out["edges"] = map.edges.size();
  out["bytes"] = std::filesystem::file_size(c.output);
  return out;
}

std::string FormatExport(const Json& r) {
  return fmt::format("{}: {} nodes and {} edges written as {} to {} ({} bytes)\n",
                     r["map"].get<std::string>(), r["nodes"].get<std::size_t>(),
                     r["edges"].get<std::size_t>(), r["format"].get<std::string>(),
                     r["output"].get<std::string>(), r["bytes"].get<std::uintmax_t>());
}

}  // namespace robohop::cli
