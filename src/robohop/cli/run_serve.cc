// robohop serve: the map viewer in the browser (server/http_server.h).
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "robohop/cli/flags.h"
#include "robohop/cli/subcommand.h"
#include "robohop/core/error.h"
#include "robohop/mapping/map_clip.h"
#include "robohop/server/http_server.h"
#include "robohop/storage/map_store.h"

namespace robohop::cli {

namespace {

struct ServeCommand {
  std::string map;
  server::ServerOptions server;
  server::ViewerOptions viewer;
  std::string replay;      // a `navigate --record` folder
  std::string clip_model;  // "" = the map's
  Device device = Device::kCpu;
};

// What the viewer takes from here: the replay folder, and the map's CLIP
// text side for /api/query (answered as `query --json`).
server::ViewerHooks Hooks(const std::shared_ptr<const TopologicalMap>& map, const ServeCommand& c) {
  server::ViewerHooks hooks;
  hooks.replay_dir = c.replay;
  hooks.map_path = c.map;
  if (!map->clip) return hooks;
  try {
    hooks.clip = std::make_shared<MapClip>(OpenMapClip(*map, c.map, c.clip_model, c.device, false, {},
                                                       [](const std::string& w) {
                                                         std::fprintf(stderr, "robohop: warning: %s\n", w.c_str());
                                                       }));
    hooks.query_map = c.map;
  } catch (const Error& e) {
    hooks.query_unavailable = e.what();
    std::fprintf(stderr, "robohop: warning: text queries are off: %s\n", e.what());
  }
  return hooks;
}

// Prints the address once serving (a JSON line with `json`).
int RunServe(ServeCommand& c, bool json) {
  RequireValid(c.server, "serve");
  RequireValid(c.viewer, "serve");
  if (!server::IsLoopbackHost(c.server.host))
    std::fprintf(stderr,
                 "robohop: warning: --host %s makes the viewer reachable from other machines; it has no "
                 "authentication and shows the whole map\n",
                 c.server.host.c_str());
  auto map = std::make_shared<const TopologicalMap>(LoadMap(c.map));
  const server::ViewerApi api(map, std::filesystem::path(c.map).filename().string(), c.viewer, Hooks(map, c));
  server::HttpServer http(api, c.server);
  const bool v6 = c.server.host.find(':') != std::string::npos;
  const std::string url = fmt::format("http://{}{}{}:{}/", v6 ? "[" : "", c.server.host, v6 ? "]" : "", http.port());
  const int sig = server::RunUntilSignal(http, [&] {
    if (json) {
      std::printf("%s\n", DumpJson({{"map", c.map}, {"url", url}, {"port", http.port()}}).c_str());
    } else {
      std::printf("robohop: serving %s at %s (Ctrl-C to stop)\n", c.map.c_str(), url.c_str());
    }
    std::fflush(stdout);
  });
  std::fprintf(stderr, "robohop: serve stopped%s\n", sig == 0 ? "" : sig == SIGINT ? " (SIGINT)" : " (SIGTERM)");
  return sig == 0 ? 1 : 0;
}

}  // namespace

std::vector<Subcommand> ViewerSubcommands() {
  return {{"serve", "Serve a map viewer in the browser (frames, segments, edges, plans, queries, replays)",
           [](CLI::App& app, bool& json) -> std::function<int()> {
             auto c = std::make_shared<ServeCommand>();
             app.add_option("map", c->map, "Map file")->required();
             // ServerOptions and ViewerOptions as declared (server/): --host,
             // --port, --threads, --request-timeout-s (today's
             // --request-timeout), ..., --max-upload-bytes, --max-query-top;
             // ranges checked at parse, naming the flag.
             AddDeclaredFlags(app, c->server);
             AddDeclaredFlags(app, c->viewer);
             app.add_option("--replay", c->replay, "A `navigate --record` folder to replay in the viewer");
             // --max-upload-bytes in MiB, as before (its range in bytes, the declared one).
             app.add_option_function<double>(
                    "--max-upload-mb",
                    [c](double mb) {
                      const double bytes = std::ceil(mb * 1024 * 1024);
                      if (!(mb > 0) || !(bytes <= 1e18))
                        throw CLI::ValidationError("--max-upload-mb", "must be > 0, got " + fmt::format("{}", mb));
                      try {
                        SetDeclaredField(c->viewer, "max_upload_bytes", "--max-upload-mb", fmt::format("{:.0f}", bytes));
                      } catch (const CLI::ValidationError& e) {
                        throw CLI::ValidationError(std::string(e.what()) + " bytes (--max-upload-bytes)");
                      }
                    },
                    "Largest image /api/localize accepts, MiB (--max-upload-bytes)")
                 ->type_name("FLOAT")
                 ->default_str(fmt::format("{}", c->viewer.max_upload_bytes / (1024.0 * 1024)));
             app.add_option("--clip-model", c->clip_model, "CLIP model folder for text queries (default: the map's)");
             AddDeviceFlag(app, c->device, "Device for the CLIP text encoder (text queries)");
             return [c, &json] { return RunServe(*c, json); };
           }}};
}

}  // namespace robohop::cli
