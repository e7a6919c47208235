// robohop merge (issue 26): maps merged into one multi-session map.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <system_error>

#include <fmt/format.h>

#include "robohop/cli/declared_flags.h"
#include "robohop/cli/session_commands.h"
#include "robohop/cli/subcommand.h"
#include "robohop/core/error.h"
#include "robohop/core/progress.h"
#include "robohop/storage/map_store.h"

namespace robohop::cli {
namespace fs = std::filesystem;

namespace {

bool SameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  const bool same = fs::equivalent(a, b, ec);
  return !ec && same;
}

// "b (3f2a...) of B.db".
std::string SessionText(const sessions::MergedSession& s) {
  return (s.name.empty() ? "session " + std::to_string(s.session) : s.name) + " (" + s.id + ") of " + s.input_label;
}

// merge --shards: the shards of one build joined into the single-run map.
MergeCommandReport RunMergeShards(const MergeCommand& c) {
  RequireUsage(c.inputs.empty() && c.into.empty(),
               "merge --shards: give only the shard folders or files (after --shards) and -o; not maps or --into");
  RequireUsage(!c.output.empty(), "merge --shards: -o OUT.db (the joined map) is required");
  const fs::path parent = fs::path(c.output).parent_path();
  Require(parent.empty() || fs::is_directory(parent),
          "-o " + c.output + ": directory " + parent.string() + " does not exist");
  Require(!fs::is_directory(c.output), "-o " + c.output + ": is a directory, not a map file");
  const std::vector<std::string> files = sessions::ListShardFiles(c.shards);
  for (const std::string& f : files)
    RequireUsage(!SameFile(f, c.output), "merge --shards: -o " + c.output + " is also a shard file");
  const MapWriteLock lock(c.output);  // refused at once while another writes it
  Require(!fs::exists(c.output) || c.overwrite, "-o " + c.output + ": file exists (pass --overwrite to replace it)");
  CheckNewMapPath(c.output, AtomicFile::Existing::kReplace);  // only a map is replaced, checked before working
  MergeCommandReport report;
  report.map = c.output;
  sessions::ShardJoinReport joined;
  ProgressBar bar("joining shards", files.size(), c.progress ? -1 : 0);
  const TopologicalMap map = sessions::JoinShardFiles(files, &joined, &report.inputs, bar.Callback());
  bar.Finish();
  SaveNewMap(map, lock, c.overwrite ? AtomicFile::Existing::kReplace : AtomicFile::Existing::kKeep);
  report.shards = joined;
  report.session = map.sessions.front();
  return report;
}

}  // namespace

MergeCommandReport RunMerge(const MergeCommand& c) {
  if (!c.shards.empty()) return RunMergeShards(c);
  RequireUsage(c.output.empty() != c.into.empty(),
               "merge: give -o OUT.db (a new map) or --into A.db (merge into A.db), not both or neither");
  RequireUsage(c.into.empty() || !c.overwrite, "merge: --overwrite goes with -o; --into replaces its map anyway");
  MergeCommandReport report;
  report.into = !c.into.empty();
  report.map = report.into ? c.into : c.output;
  if (report.into) report.inputs.push_back(c.into);
  report.inputs.insert(report.inputs.end(), c.inputs.begin(), c.inputs.end());
  RequireUsage(report.inputs.size() >= 2, "merge: give at least two maps (" +
                                              std::to_string(report.inputs.size()) + " given)");
  RequireValid(c.merge, "merge: invalid option");
  for (std::size_t i = 0; i < report.inputs.size(); ++i) {
    const std::string& in = report.inputs[i];
    Require(fs::is_regular_file(in), "merge: " + in + ": no such map file");
    if (!report.into)
      RequireUsage(!SameFile(in, c.output), "merge: -o " + c.output + " is also an input; merge into it with --into " +
                                                c.output);
    else if (i > 0)
      RequireUsage(!SameFile(in, c.into), "merge: " + in + " is the --into map itself");
  }
  if (!report.into) {
    const fs::path parent = fs::path(c.output).parent_path();
    Require(parent.empty() || fs::is_directory(parent),
            "-o " + c.output + ": directory " + parent.string() + " does not exist");
    Require(!fs::is_directory(c.output), "-o " + c.output + ": is a directory, not a map file");
  }

  // The output's write lock first: a second writer (merge, map --append) is
  // refused at once, before anything is computed.
  const MapWriteLock lock(report.map);
  const AtomicFile::Existing existing =
      report.into || c.overwrite ? AtomicFile::Existing::kReplace : AtomicFile::Existing::kKeep;
  if (!report.into) {
    Require(!fs::exists(c.output) || c.overwrite, "-o " + c.output + ": file exists (pass --overwrite to replace it)");
    CheckNewMapPath(c.output, AtomicFile::Existing::kReplace);  // only a map is replaced, checked before working
  }

  // Every input's graph, checked before any is merged (a mismatched last
  // input is refused before the others are linked).
  sessions::MergeCheck check;
  std::size_t nodes = 0;
  {
    MapParts graph;
    graph.masks = false;
    graph.vectors = false;
    for (const std::string& in : report.inputs) {
      const TopologicalMap map = LoadMap(in, graph);
      check.Add(map, in);
      nodes += map.NumNodes();
    }
  }
  sessions::Merger merger(c.merge, nodes);
  {
    ProgressBar bar("reading maps", report.inputs.size(), c.progress ? -1 : 0);
    for (std::size_t i = 0; i < report.inputs.size(); ++i) {
      merger.Add({LoadMap(report.inputs[i]), report.inputs[i]});
      bar.Update(i + 1);
    }
    bar.Finish();
  }
  ProgressBar bar("linking sessions", merger.FramesToLink(), c.progress ? -1 : 0);
  sessions::MergeResult result = merger.Finish(bar.Callback());
  bar.Finish();
  SaveNewMap(result.map, lock, existing);

  report.merge = std::move(result.report);
  report.warnings = report.merge.warnings;
  if (!report.merge.Connected()) {
    std::string list;
    for (const std::uint32_t s : report.merge.disconnected_sessions)
      list += (list.empty() ? "" : ", ") + SessionText(report.merge.sessions[s]);
    report.warnings.push_back("no cross-session edge joins " + list + " to " +
                              SessionText(report.merge.sessions[0]) +
                              " (plans cannot cross to them; pass --require-connected to refuse such a merge)");
  }
  return report;
}

Json ResultJson(const MergeCommandReport& r) {
  if (r.shards) {
    const sessions::ShardJoinReport& j = *r.shards;
    return {{"map", r.map},
            {"shards", r.inputs},
            {"shard_count", j.shards},
            {"frames", j.frames},
            {"nodes", j.nodes},
            {"edges", j.edges},
            {"boundary_edges", j.boundary_edges},
            {"closing_edges", j.closing_edges},
            {"frame_pairs_joined", j.frame_pairs_joined},
            {"session", {{"id", r.session.id}, {"name", r.session.name}, {"created", r.session.created}}}};
  }
  const sessions::MergeReport& m = r.merge;
  Json sessions = Json::array();
  for (const sessions::MergedSession& s : m.sessions)
    sessions.push_back({{"session", s.session}, {"id", s.id}, {"name", s.name}, {"input", s.input},
                        {"file", s.input_label}, {"frames", s.frames}, {"nodes", s.nodes}, {"linked", s.linked}});
  Json pairs = Json::array();
  for (const sessions::SessionPairEdges& p : m.cross_session_edges)
    pairs.push_back({{"a", p.a}, {"b", p.b}, {"a_id", m.sessions[p.a].id}, {"b_id", m.sessions[p.b].id},
                     {"edges", p.edges}, {"added", p.added}});
  Json disconnected = Json::array();
  for (const std::uint32_t s : m.disconnected_sessions)
    disconnected.push_back({{"session", s}, {"id", m.sessions[s].id}, {"name", m.sessions[s].name},
                            {"file", m.sessions[s].input_label}});
  return {{"map", r.map},
          {"into", r.into},
          {"inputs", r.inputs},
          {"sessions", sessions},
          {"sessions_in", m.sessions_in},
          {"sessions_out", m.sessions_out},
          {"frames", m.frames},
          {"nodes", m.nodes},
          {"edges", m.edges},
          {"cross_session_edges", pairs},
          {"added_cross_session_edges", m.added_cross_session_edges},
          {"frame_pairs_examined", m.frame_pairs_examined},
          {"components", m.components},
          {"largest_component_nodes", m.largest_component_nodes},
          {"session_groups", m.session_groups},
          {"disconnected_sessions", disconnected},
          {"connected", m.Connected()},
          {"warnings", r.warnings}};
}

std::string FormatMerge(const MergeCommandReport& r) {
  if (r.shards) {
    const sessions::ShardJoinReport& j = *r.shards;
    return fmt::format("{}: {} shards joined, {} frames, {} nodes, {} edges ({} across shard boundaries, {} "
                       "closing the loop)\n",
                       r.map, j.shards, j.frames, j.nodes, j.edges, j.boundary_edges, j.closing_edges);
  }
  const sessions::MergeReport& m = r.merge;
  std::size_t linked = 0;
  for (const sessions::MergedSession& s : m.sessions) linked += s.linked ? 1 : 0;
  std::string out = fmt::format(
      "{}: {} sessions from {} maps ({} linked), {} frames, {} nodes, {} cross-session edges added "
      "({} frame pairs examined)\n",
      r.map, m.sessions_out, m.inputs, linked, m.frames, m.nodes, m.added_cross_session_edges,
      m.frame_pairs_examined);
  for (const sessions::MergedSession& s : m.sessions)
    out += fmt::format("  session {}: {}, {} frames, {} nodes\n", s.session, SessionText(s), s.frames, s.nodes);
  for (const sessions::SessionPairEdges& p : m.cross_session_edges)
    out += fmt::format("  sessions {} - {}: {} cross-session edges ({} added)\n", p.a, p.b, p.edges, p.added);
  out += fmt::format("  {} connected components (largest {} nodes); {}\n", m.components, m.largest_component_nodes,
                     m.Connected() ? "every session is joined to the first"
                                   : fmt::format("{} of {} sessions not joined to the first",
                                                 m.disconnected_sessions.size(), m.sessions_out));
  return out;
}

std::vector<Subcommand> SessionSubcommands() {
  return {
      {"merge", "Merge maps into one multi-session map (each appended session linked to the ones before it)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<MergeCommand>();
         app.add_option("maps", c->inputs, "Map files, in order (the first's node ids are kept)");
         app.add_option("--shards", c->shards,
                        "Instead of maps: the shard folders or files of one `map --shard K/N` build, joined into "
                        "the map one `robohop map` run of all the images writes (-o)")
             ->expected(1, -1);
         app.add_option("-o,--output", c->output, "Map file to write");
         app.add_option("--into", c->into, "Merge the maps into this map (replaced atomically; readers keep theirs)");
         app.add_flag("--overwrite", c->overwrite, "With -o: replace an existing map file");
         // MergeOptions as declared: --link-candidate-frames, ...,
         // --require-connected (a bare switch).
         AddDeclaredFlags(app, c->merge, {.switches = {"require_connected"}, .name_fields = true});
         return [c, &json] {
           c->progress = !json;
           const MergeCommandReport r = RunMerge(*c);
           for (const std::string& w : r.warnings) std::fprintf(stderr, "robohop: warning: %s\n", w.c_str());
           return Emit(r, json, FormatMerge);
         };
       }},
  };
}

}  // namespace robohop::cli
