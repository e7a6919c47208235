// robohop export: a map file as GraphML, an edge list or NumPy .npz.
#include <filesystem>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/export/export.h"
#include "robohop/storage/map_store.h"

namespace robohop::cli {

ExportReport RunExport(const ExportCommand& c) {
  Require(!c.output.empty() || !c.format.empty(),
          "give --output, --format or both (without --output the file is the map's path "
          "with the format's extension)");
  const ExportFormat format =
      c.format.empty() ? ExportFormatFromPath(c.output) : ParseExportFormat(c.format);
  const std::string output =
      !c.output.empty()
          ? c.output
          : std::filesystem::path(c.map).replace_extension(ExportFormatName(format)).string();
  Require(output != c.map, output + ": the export would overwrite the map file");
  const TopologicalMap map = LoadMap(c.map);
  ExportMap(map, format, output);
  ExportReport out;
  out.map = c.map;
  out.output = output;
  out.format = format;
  out.nodes = map.NumNodes();
  out.edges = map.edges.size();
  out.bytes = std::filesystem::file_size(output);
  return out;
}

Json ResultJson(const ExportReport& r) {
  Json out;
  out["map"] = r.map;
  out["output"] = r.output;
  out["format"] = ExportFormatName(r.format);
  out["nodes"] = r.nodes;
  out["edges"] = r.edges;
  out["bytes"] = r.bytes;
  return out;
}

std::string FormatExport(const ExportReport& r) {
  return fmt::format("{}: {} nodes and {} edges written as {} to {} ({} bytes)\n", r.map, r.nodes, r.edges,
                     ExportFormatName(r.format), r.output, r.bytes);
}

}  // namespace robohop::cli
