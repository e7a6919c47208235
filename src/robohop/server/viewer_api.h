// The map viewer's JSON API (`robohop serve`), independent of the HTTP
// library: requests in (method, path, query parameters, body), responses out
// (status, content type, body). http_server.h puts it behind a socket; tests
// call it directly.
//
// Routes (GET unless stated; F = frame id, K = replay step, decimal):
//   /, /index.html, /viewer.js, /viewer.css   the page (web_assets.h)
//   /api/info                     map counts, sessions (report::
//                                 MapSummaryJson), frame sizes and sessions,
//                                 what is available
//   /api/frames/F                 its session, segments (node, area, bbox,
//                                 centroid, intra/inter/cross_session
//                                 degrees, key: report::NodeKeyJson), intra
//                                 edges, inter and cross-session neighbours
//                                 (the stored edge's type, their session)
//   /api/session_links            the frame pairs joined by cross-session
//                                 edges (a merged map's links between its
//                                 sessions): a, b, their sessions, edges
//   /api/frames/F/image.png       the frame's image at the map's frame size
//   /api/frames/F/labels.png      segment labels: pixel = segment index + 1
//                                 as R + 256 G (0 = none; smaller segments
//                                 on top), for outlines and hit tests
//   /api/frames/F/figure.png      `draw frame` (DrawFrame)
//   /api/plan?from=N|from_frame=F&to=M|to_frame=G[&mode=intra-dt|intra-all|da-all]
//                                 report::PlanJson (as `plan --json`) + "frames"
//   /api/plan.png?...             `draw plan` (DrawPlan) of the same plan
//   /api/query?text=T[&top=5]     queries' AnswerQuery written by
//                                 report::QueryJson (as `query --json`);
//                                 400 when the map has no CLIP vectors
//   POST /api/localize            body: a JPEG/PNG/WebP image; the
//                                 LocalizationJson of it against the map
//                                 (with the session it localized in)
//                                 (400 when it does not scale to the map's
//                                 frame size: RequireMapSize, as `localize`)
//   /api/replay                   a `navigate --record` folder: steps, commands
//   /api/replay/K.png             its frame K
// Errors are JSON {"error": "..."}: 400 malformed, 404 unknown path or id,
// 405 wrong method, 413 too large, 500 internal (never a crash).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "robohop/core/fields.h"
#include "robohop/core/image_io.h"
#include "robohop/core/map.h"

namespace robohop {
struct MapClip;  // mapping/map_clip.h
}

namespace robohop::server {

using Json = nlohmann::json;

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

struct ViewerOptions {
  // Largest uploaded image for /api/localize, bytes; [1, 256 MiB].
  std::size_t max_upload_bytes = 16u << 20;
  // Largest decoded upload, pixels (width x height); [1, kMaxImagePixels].
  std::uint64_t max_upload_pixels = 4096u * 4096u;
  // Most bytes of frame PNGs kept in memory (image/labels); later frames
  // are encoded per request. >= 0.
  std::size_t png_cache_bytes = 256u << 20;
  // /api/query: most results per query; [1, 1000].
  int max_query_top = 100;

  // The fields, once (core/fields.h): `robohop serve --max-upload-bytes`
  // (and --max-upload-mb, in MiB), --max-upload-pixels, --png-cache-bytes,
  // --max-query-top derive from it.
  template <class V>
  void Describe(V& v) {
    using fields::In;
    v(max_upload_bytes, {.name = "max_upload_bytes", .range = In(1, 256 << 20), .unit = "bytes",
                         .doc = "largest uploaded image /api/localize accepts"});
    v(max_upload_pixels, {.name = "max_upload_pixels", .range = In(1, static_cast<double>(kMaxImagePixels)),
                          .unit = "pixels", .doc = "largest decoded upload (width x height)"});
    v(png_cache_bytes, {.name = "png_cache_bytes", .unit = "bytes",
                        .doc = "frame PNGs kept in memory (image, labels); later frames encoded per request"});
    v(max_query_top, {.name = "max_query_top", .range = In(1, 1000), .doc = "/api/query: most results per query"});
  }
  // The declared ranges.
  bool IsValid(std::string* error) const;
};

// What the API takes from its front end (opened there: models, folders).
struct ViewerHooks {
  // /api/query: the map's CLIP text side (OpenMapClip, with the map's stuff
  // flags; its encoder serves one query at a time), and the map as `robohop
  // query` names it (the answer's "map"). Null: queries say why they are
  // unavailable (`query_unavailable`). Errors of a query are 400s.
  std::shared_ptr<MapClip> clip;
  std::string query_map;
  std::string query_unavailable = "this map has no CLIP vectors (build it with `robohop map ... --clip-model DIR`)";
  // A `navigate --record` folder to replay ("" = none). Its frame_NNNNN.png
  // files are listed once when the API is made; its run.json (written by
  // navigate --record) gives the commands.
  std::string replay_dir;
  // The map file (as given): /api/localize searches the retrieval index
  // `robohop index` stored in it when current (Localizer's map_path;
  // warnings to stderr). "" = built in memory.
  std::string map_path;
};

class ViewerApi {
 public:
  // `map` must have its masks (LoadMap with MapParts{} defaults). `map_name`
  // is shown in /api/info. Throws robohop::Error on invalid options, an
  // invalid map, or an unreadable replay folder.
  ViewerApi(std::shared_ptr<const TopologicalMap> map, std::string map_name, const ViewerOptions& options,
            ViewerHooks hooks = {});
  ~ViewerApi();
  ViewerApi(const ViewerApi&) = delete;
  ViewerApi& operator=(const ViewerApi&) = delete;

  // Answers one request; never throws. Thread-safe (concurrent calls are
  // the HTTP server's normal case). `params` are the decoded query
  // parameters (one value each).
  ApiResponse Handle(const std::string& method, const std::string& path,
                     const std::map<std::string, std::string>& params, const std::string& body = "") const;

  const ViewerOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// {"error": message} with `status`.
ApiResponse ErrorResponse(int status, const std::string& message);

}  // namespace robohop::server
