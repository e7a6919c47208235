// Test-only map helpers (test_maps.h).
#include "robohop/testing/test_maps.h"

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <sqlite3.h>

namespace robohop::testing {


TopologicalMap RandomMap(const std::vector<int>& frame_sizes, int dims,
                                std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ux(0.f, 640.f), uy(0.f, 480.f);
  std::normal_distribution<float> gauss(0.f, 1.f);
  TopologicalMap map;
  for (std::size_t f = 0; f < frame_sizes.size(); ++f) {
    map.frames.push_back(Frame{FrameId(static_cast<std::uint32_t>(f)), "", 640, 480});
    for (int k = 0; k < frame_sizes[f]; ++k) {
      Node n;
      n.id = NodeId(static_cast<std::uint32_t>(map.nodes.size()));
      n.frame = FrameId(static_cast<std::uint32_t>(f));
      n.segment_index = static_cast<std::uint32_t>(k);
      n.x = ux(rng);
      n.y = uy(rng);
      map.nodes.push_back(n);
      map.segments.emplace_back();
    }
  }
  map.descriptors.resize(static_cast<Eigen::Index>(map.nodes.size()), dims);
  for (Eigen::Index i = 0; i < map.descriptors.rows(); ++i)
    for (Eigen::Index j = 0; j < dims; ++j) map.descriptors(i, j) = gauss(rng);
  NormalizeRows(map.descriptors);
  return map;
}


FrameId AddFrame(TopologicalMap& map, cv::Size size) {
  const FrameId id(static_cast<std::uint32_t>(map.frames.size()));
  map.frames.push_back({id, "", size.width, size.height});
  return id;
}

NodeId AddSegment(TopologicalMap& map, const cv::Mat& mask) {
  const FrameId frame(static_cast<std::uint32_t>(map.frames.size() - 1));
  const NodeId id(static_cast<std::uint32_t>(map.nodes.size()));
  std::uint32_t index = 0;
  for (const Node& n : map.nodes) index += n.frame == frame;
  Segment s = MakeSegment(EncodeMask(mask));
  map.nodes.push_back({id, frame, index, s.centroid_x, s.centroid_y});
  map.segments.push_back(std::move(s));
  return id;
}

NodeId AddRect(TopologicalMap& map, cv::Rect rect) {
  const Frame& f = map.frames.back();
  cv::Mat mask = cv::Mat::zeros(f.height, f.width, CV_8U);
  mask(rect & cv::Rect(0, 0, f.width, f.height)).setTo(255);
  return AddSegment(map, mask);
}

NodeId AddDisc(TopologicalMap& map, cv::Point centre, int radius) {
  const Frame& f = map.frames.back();
  cv::Mat mask = cv::Mat::zeros(f.height, f.width, CV_8U);
  cv::circle(mask, centre, radius, cv::Scalar(255), cv::FILLED);
  return AddSegment(map, mask);
}

void FinishMap(TopologicalMap& map) {
  map.descriptors = Matrix::Zero(static_cast<Eigen::Index>(map.nodes.size()), 4);
  map.descriptors.col(0).setOnes();
  map.descriptor_name = "test";
  map.Validate();
}

cv::Mat GradientImage(cv::Size size) {
  cv::Mat im(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      im.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<std::uint8_t>(40 + 150 * x / size.width),
                                         static_cast<std::uint8_t>(60 + 120 * y / size.height), 90);
  return im;
}


TopologicalMap MakeTestMap(const TestMapOptions& o) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  std::normal_distribution<float> gauss;
  TopologicalMap map;
  map.descriptor_name = "test-descriptor";
  map.build_options_json = R"({"graph":{"intra":"delaunay"},"seed":)" + std::to_string(o.seed) + "}";
  const int n = o.frames * o.nodes_per_frame;
  map.descriptors = Matrix(n, o.descriptor_dim);
  for (int i = 0; i < map.descriptors.size(); ++i) map.descriptors.data()[i] = gauss(rng);
  NormalizeRows(map.descriptors);
  if (o.clip_dim > 0) {
    map.clip = Matrix(n, o.clip_dim);
    for (int i = 0; i < map.clip->size(); ++i) map.clip->data()[i] = gauss(rng);
  }
  for (int s = 0; s < o.sessions; ++s) {
    Session r;
    char id[33];
    std::snprintf(id, sizeof id, "%08x%08x%08x%08x", o.seed, unsigned(s), unsigned(rng()), unsigned(rng()));
    r.id = id;
    r.name = "session-" + std::to_string(s);
    r.created = "2026-12-22T06:3" + std::to_string(s % 10) + ":00Z";
    r.source = "frames/session " + std::to_string(s);
    r.build_options_json = map.build_options_json;
    r.descriptor_name = map.descriptor_name;
    r.descriptor_dim = o.descriptor_dim;
    map.sessions.push_back(std::move(r));
  }
  const auto session_of = [&](int f) {
    return o.sessions > 0 ? static_cast<std::uint32_t>(f * o.sessions / o.frames) : 0u;
  };
  for (int f = 0; f < o.frames; ++f) {
    map.frames.push_back(
        {FrameId(f), "frames/im é " + std::to_string(f) + ".png", o.width, o.height, session_of(f)});
    const int first = f * o.nodes_per_frame;
    for (int k = 0; k < o.nodes_per_frame; ++k) {
      cv::Mat mask(o.height, o.width, CV_8UC1, cv::Scalar(0));
      const cv::Point c(static_cast<int>(unit(rng) * o.width), static_cast<int>(unit(rng) * o.height));
      cv::circle(mask, c, 2 + static_cast<int>(unit(rng) * o.height / 3), cv::Scalar(255), -1);
      cv::rectangle(mask, cv::Rect(0, 0, 1 + k, 2), cv::Scalar(255), -1);  // never empty
      Segment seg = MakeSegment(EncodeMask(mask));
      seg.predicted_iou = unit(rng);
      seg.stability_score = unit(rng);
      const int id = first + k;
      map.nodes.push_back({NodeId(id), FrameId(f), std::uint32_t(k), seg.centroid_x, seg.centroid_y});
      map.segments.push_back(std::move(seg));
      if (k > 0) map.edges.push_back(MakeEdge(NodeId(id - 1), NodeId(id), EdgeType::kIntra));
    }
    if (o.keypoints_per_frame > 0) {
      FrameKeypoints kp;
      const int count = f == 1 ? 0 : o.keypoints_per_frame;
      kp.descriptor_bytes = count > 0 ? 32 : 0;
      for (int i = 0; i < count; ++i) {
        kp.x.push_back(unit(rng) * (o.width - 1));
        kp.y.push_back(unit(rng) * (o.height - 1));
        kp.segment.push_back(static_cast<std::int32_t>(i % (o.nodes_per_frame + 1)) - 1);
        for (int b = 0; b < 32; ++b) kp.descriptors.push_back(static_cast<std::uint8_t>(rng()));
      }
      map.keypoints.push_back(std::move(kp));
    }
    if (f == 0) continue;
    const bool cross = session_of(f) != session_of(f - 1);
    for (int k = 0; k < o.nodes_per_frame; ++k) {
      const int a = first - o.nodes_per_frame + k, b = first + (k * 2) % o.nodes_per_frame;
      const float sim = map.descriptors.row(a).dot(map.descriptors.row(b));
      map.edges.push_back(cross ? MakeEdge(NodeId(b), NodeId(a), EdgeType::kCrossSession, sim, 10 + k)
                                : MakeEdge(NodeId(b), NodeId(a), EdgeType::kInter, sim));
    }
  }
  return map;
}

TopologicalMap PrefixMap(const TopologicalMap& map, std::size_t frames) {
  TopologicalMap p = map;
  const std::uint32_t nodes = map.FrameNodes(FrameId(static_cast<std::uint32_t>(frames))).first.value;
  p.frames.resize(frames);
  p.nodes.resize(nodes);
  p.segments.resize(nodes);
  p.descriptors = map.descriptors.topRows(nodes);
  if (map.clip) p.clip = map.clip->topRows(nodes);
  if (!map.keypoints.empty()) p.keypoints.resize(frames);
  p.edges.clear();
  for (const Edge& e : map.edges)
    if (e.target.value < nodes) p.edges.push_back(e);
  p.stale_nodes.clear();
  for (const StaleNode& m : map.stale_nodes)
    if (m.node.value < nodes) p.stale_nodes.push_back(m);
  return p;
}

void ExpectMapsEqual(const TopologicalMap& a, const TopologicalMap& b) {
  EXPECT_EQ(a.descriptor_name, b.descriptor_name);
  EXPECT_EQ(a.build_options_json, b.build_options_json);
  // A map without session records is stored as one session (storage writes
  // one for it): `actual` may then hold that one record.
  if (a.sessions.empty()) {
    EXPECT_LE(b.sessions.size(), 1u);
  } else {
    ASSERT_EQ(a.sessions.size(), b.sessions.size());
    for (std::size_t i = 0; i < a.sessions.size(); ++i) {
      SCOPED_TRACE("session " + std::to_string(i));
      const Session &x = a.sessions[i], &y = b.sessions[i];
      EXPECT_EQ(x.id, y.id);
      EXPECT_EQ(x.name, y.name);
      EXPECT_EQ(x.created, y.created);
      EXPECT_EQ(x.source, y.source);
      EXPECT_EQ(x.build_options_json, y.build_options_json);
      EXPECT_EQ(x.descriptor_name, y.descriptor_name);
      EXPECT_EQ(x.descriptor_dim, y.descriptor_dim);
    }
  }
  ASSERT_EQ(a.stale_nodes.size(), b.stale_nodes.size());
  for (std::size_t i = 0; i < a.stale_nodes.size(); ++i) {
    EXPECT_EQ(a.stale_nodes[i].node, b.stale_nodes[i].node);
    EXPECT_EQ(a.stale_nodes[i].last_seen_session, b.stale_nodes[i].last_seen_session);
    EXPECT_EQ(a.stale_nodes[i].stale_in_session, b.stale_nodes[i].stale_in_session);
  }
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(a.frames[i].id, b.frames[i].id);
    EXPECT_EQ(a.frames[i].source_path, b.frames[i].source_path);
    EXPECT_EQ(a.frames[i].width, b.frames[i].width);
    EXPECT_EQ(a.frames[i].height, b.frames[i].height);
    EXPECT_EQ(a.frames[i].session, b.frames[i].session);
  }
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    SCOPED_TRACE("node " + std::to_string(i));
    const Node &x = a.nodes[i], &y = b.nodes[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.frame, y.frame);
    EXPECT_EQ(x.segment_index, y.segment_index);
    EXPECT_EQ(x.x, y.x);
    EXPECT_EQ(x.y, y.y);
    const Segment &s = a.segments[i], &t = b.segments[i];
    EXPECT_EQ(s.mask, t.mask);
    EXPECT_EQ(s.bbox, t.bbox);
    EXPECT_EQ(s.area, t.area);
    EXPECT_EQ(s.centroid_x, t.centroid_x);
    EXPECT_EQ(s.centroid_y, t.centroid_y);
    EXPECT_EQ(s.predicted_iou, t.predicted_iou);
    EXPECT_EQ(s.stability_score, t.stability_score);
  }
  ASSERT_EQ(a.descriptors.rows(), b.descriptors.rows());
  ASSERT_EQ(a.descriptors.cols(), b.descriptors.cols());
  EXPECT_TRUE(a.descriptors == b.descriptors);
  ASSERT_EQ(a.clip.has_value(), b.clip.has_value());
  if (a.clip) {
    ASSERT_EQ(a.clip->rows(), b.clip->rows());
    ASSERT_EQ(a.clip->cols(), b.clip->cols());
    EXPECT_TRUE(*a.clip == *b.clip);
  }
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  for (std::size_t f = 0; f < a.keypoints.size(); ++f) {
    SCOPED_TRACE("keypoints of frame " + std::to_string(f));
    EXPECT_EQ(a.keypoints[f].x, b.keypoints[f].x);
    EXPECT_EQ(a.keypoints[f].y, b.keypoints[f].y);
    EXPECT_EQ(a.keypoints[f].descriptor_bytes, b.keypoints[f].descriptor_bytes);
    EXPECT_EQ(a.keypoints[f].descriptors, b.keypoints[f].descriptors);
    EXPECT_EQ(a.keypoints[f].segment, b.keypoints[f].segment);
  }
  ASSERT_EQ(a.edges.size(), b.edges.size());
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    SCOPED_TRACE("edge " + std::to_string(i));
    EXPECT_EQ(a.edges[i].source, b.edges[i].source);
    EXPECT_EQ(a.edges[i].target, b.edges[i].target);
    EXPECT_EQ(a.edges[i].type, b.edges[i].type);
    EXPECT_EQ(a.edges[i].similarity, b.edges[i].similarity);
    EXPECT_EQ(a.edges[i].inliers, b.edges[i].inliers);
  }
}

void MakeOldSchema(const std::string& path, int version) {
  ExecuteRawSql(path,
                "DROP TABLE sessions; DROP TABLE stale_nodes; ALTER TABLE frames DROP COLUMN session; "
                "CREATE TABLE edges_old(source INTEGER NOT NULL REFERENCES segments(node_id), "
                "target INTEGER NOT NULL REFERENCES segments(node_id), "
                "type INTEGER NOT NULL CHECK(type IN (0, 1)), similarity REAL NOT NULL, "
                "PRIMARY KEY(source, target, type)); "
                "INSERT INTO edges_old SELECT source, target, type, similarity FROM edges ORDER BY rowid; "
                "DROP TABLE edges; ALTER TABLE edges_old RENAME TO edges; PRAGMA user_version = 2;");
  if (version == 1) ExecuteRawSql(path, "DROP TABLE keypoints; PRAGMA user_version = 1;");
}

void ExecuteRawSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr),
            SQLITE_OK)
      << path;
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  const std::string text = message ? message : "";
  sqlite3_free(message);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << sql << ": " << text;
}

std::string QueryRawText(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_stmt* stmt = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  if (rc == SQLITE_OK) rc = sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr);
  if (rc == SQLITE_OK) rc = sqlite3_step(stmt);
  EXPECT_TRUE(rc == SQLITE_ROW || rc == SQLITE_DONE) << sql << ": " << sqlite3_errmsg(db);
  std::string result;
  if (rc == SQLITE_ROW && sqlite3_column_text(stmt, 0))
    result = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return result;
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace robohop::testing
