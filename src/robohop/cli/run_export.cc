// robohop export: a map file as GraphML, an edge list or NumPy .npz.
#include <filesystem>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/export/export.h"
#include "robohop/storage/map_store.h"

namespace robohop::cli {

Json RunExport(const ExportCommand& c) {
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
  Json out;
  out["map"] = c.map;
  out["output"] = output;
  out["format"] = ExportFormatName(format);
  out["nodes"] = map.NumNodes();
  out["edges"] = map.edges.size();
  out["bytes"] = std::filesystem::file_size(output);
  return out;
}

std::string FormatExport(const Json& r) {
  return fmt::format("{}: {} nodes and {} edges written as {} to {} ({} bytes)\n",
                     r["map"].get<std::string>(), r["nodes"].get<std::size_t>(),
                     r["edges"].get<std::size_t>(), r["format"].get<std::string>(),
                     r["output"].get<std::string>(), r["bytes"].get<std::uintmax_t>());
}

}  // namespace robohop::cli
