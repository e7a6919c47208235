// The `robohop._robohop` extension, third part: open-vocabulary queries with
// the user's own text encoder (a Python callable, e.g. their PyTorch CLIP)
// over the library's queries module: the query answerer (AnswerQuery, as
// `robohop query`; its JSON report::QueryJson), RankNodes, FlagStuff,
// SelectRelational, ParseRelational. Nothing is ranked or planned here; the
// library does it.
#include <algorithm>
#include <mutex>
#include <optional>

#include <pybind11/stl.h>

#include "bind.h"
#include "robohop/core/error.h"
#include "robohop/mapping/map_clip.h"
#include "robohop/queries/answer.h"
#include "robohop/queries/relational.h"
#include "robohop/queries/stuff.h"
#include "robohop/queries/text_query.h"
#include "robohop/report/query.h"

namespace robohop::python {

namespace {

std::string TypeName(const py::handle& obj) { return py::str(py::type::of(obj).attr("__name__")); }

std::string ShapeOf(const py::array& a) { return py::str(a.attr("shape")); }

// A 1-D float embedding given directly (not text).
Vector EmbeddingArg(const py::handle& obj, const char* name) {
  const py::array a = py::module_::import("numpy").attr("asarray")(obj);
  if (a.dtype().kind() != 'f')
    throw py::type_error(std::string(name) + ": expected a str or a 1-D float32 embedding, got " +
                         (py::isinstance<py::array>(obj) ? "dtype " + std::string(py::str(a.dtype())) : TypeName(obj)));
  if (a.ndim() != 1 || a.shape(0) < 1)
    throw py::value_error(std::string(name) + ": expected a 1-D embedding, got shape " + ShapeOf(a));
  const auto c = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  Vector v = Eigen::Map<const Vector>(c.data(), a.shape(0));
  if (!v.allFinite()) throw py::value_error(std::string(name) + ": contains NaN or infinity");
  return v;
}

// Text (encoded by `encoder`) or an embedding, as one vector.
Vector QueryArg(const py::handle& query, const py::handle& encoder, const char* name) {
  if (py::isinstance<py::str>(query)) {
    if (encoder.is_none())
      throw py::type_error(std::string("encoder: required for a text ") + name + " (a callable str -> embedding)");
    const Matrix e = EncoderArg(encoder, "encoder")->Encode({query.cast<std::string>()});
    return e.row(0).transpose();
  }
  return EmbeddingArg(query, name);
}

py::array_t<std::int64_t> NodeArray(const std::vector<NodeScore>& scores) {
  py::array_t<std::int64_t> a(static_cast<py::ssize_t>(scores.size()));
  for (std::size_t i = 0; i < scores.size(); ++i) a.mutable_data()[i] = scores[i].node.value;
  return a;
}

py::array_t<float> ScoreArray(const std::vector<NodeScore>& scores) {
  py::array_t<float> a(static_cast<py::ssize_t>(scores.size()));
  for (std::size_t i = 0; i < scores.size(); ++i) a.mutable_data()[i] = scores[i].score;
  return a;
}

py::list ScoreList(const std::vector<NodeScore>& scores) {
  py::list out;
  for (const NodeScore& s : scores) out.append(py::make_tuple(s.node.value, s.score));
  return out;
}

py::object IdOrNone(NodeId id) { return id.valid() ? py::object(py::int_(id.value)) : py::none(); }

// robohop.QueryAnswer: the library's typed answer and the map it is about.
struct PyQueryAnswer {
  MapPtr map;
  QueryAnswer answer;
  bool relational() const { return answer.kind == QueryKind::kRelational; }
};

// AnswerQuery with the user's encoder: the query's texts and the map's stuff
// labels (when it flags stuff, as OpenMapClip) are encoded first, with the
// GIL held, then the library answers with the GIL released.
PyQueryAnswer Query(const MapPtr& map, const py::object& encoder_arg,
                    const QueryRequest& request, bool include_stuff, const std::string& map_name) {
  if (!map) throw py::type_error("map: expected a robohop.Map");
  std::string error;
  if (!request.IsValid(&error)) throw py::value_error(error);
  const std::shared_ptr<PyTextEncoder> encoder = EncoderArg(encoder_arg, "encoder");
  Require(map->clip.has_value(), "the map has no CLIP vectors (Map.set_clip, or build it with --clip-model)");
  QueryParse parse;
  {
    py::gil_scoped_release release;  // an LLM request may take seconds
    parse = ParseQuery(request);
  }
  std::vector<std::string> texts = QueryTexts(request, parse);
  const std::optional<StuffOptions> stuff = include_stuff ? std::nullopt : MapStuffRule(*map);
  if (stuff) {
    texts.insert(texts.end(), stuff->labels.begin(), stuff->labels.end());
    texts.insert(texts.end(), stuff->thing_labels.begin(), stuff->thing_labels.end());
  }
  Matrix e = encoder->Encode(texts);
  CheckClipDim(*map, e.cols(), "encoder");
  PreparedEncoder prepared(texts, std::move(e));
  PyQueryAnswer out{map, {}};
  {
    py::gil_scoped_release release;
    std::shared_lock lock(ClipMutex());
    const std::vector<bool> flags = stuff ? FlagStuff(*map, prepared, *stuff) : std::vector<bool>{};
    out.answer = AnswerQuery(*map, prepared, flags.empty() ? nullptr : &flags, request, parse);
  }
  out.answer.map = map_name;
  return out;
}

}  // namespace

std::shared_mutex& ClipMutex() {
  static std::shared_mutex mutex;
  return mutex;
}

Matrix PyTextEncoder::Rows(const py::handle& result, std::size_t texts) {
  const py::array a = py::module_::import("numpy").attr("asarray")(result);
  if (a.dtype().kind() != 'f')
    throw py::type_error("encoder: the callable returned " +
                         (py::isinstance<py::array>(result) ? "dtype " + std::string(py::str(a.dtype()))
                                                            : TypeName(result)) +
                         "; expected float32 embeddings (a numpy array or a CPU tensor)");
  const bool ok = batched_ ? a.ndim() == 2 && static_cast<std::size_t>(a.shape(0)) == texts
                           : a.ndim() == 1 || (a.ndim() == 2 && a.shape(0) == 1);
  if (!ok || a.shape(a.ndim() - 1) < 1)
    throw py::value_error("encoder: the callable returned shape " + ShapeOf(a) + (batched_ ? " for " + std::to_string(texts) +
                          " texts; expected (" + std::to_string(texts) + ", D)" : " for one text; expected (D,) or (1, D)"));
  const long dim = static_cast<long>(a.shape(a.ndim() - 1));
  if (dim_ != 0 && dim != dim_)
    throw py::value_error("encoder: the callable returned " + std::to_string(dim) + "-dimensional embeddings, " +
                          "earlier calls " + std::to_string(dim_));
  const auto c = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  Matrix m = Eigen::Map<const Matrix>(c.data(), batched_ ? a.shape(0) : 1, dim);
  if (!m.allFinite()) throw py::value_error("encoder: the callable returned NaN or infinity");
  dim_ = static_cast<int>(dim);
  return m;
}

Matrix PyTextEncoder::Encode(const std::vector<std::string>& texts) {
  py::gil_scoped_acquire gil;
  Matrix out;
  if (batched_) {
    out = Rows(fn_(py::cast(texts)), texts.size());
  } else {
    for (std::size_t i = 0; i < texts.size(); ++i) {
      const Matrix row = Rows(fn_(py::str(texts[i])), 1);
      if (i == 0) out.resize(static_cast<Eigen::Index>(texts.size()), row.cols());
      out.row(static_cast<Eigen::Index>(i)) = row.row(0);
    }
  }
  NormalizeRows(out);
  return out;
}

Matrix PreparedEncoder::Encode(const std::vector<std::string>& texts) {
  Matrix out(static_cast<Eigen::Index>(texts.size()), rows_.cols());
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const auto it = std::find(texts_.begin(), texts_.end(), texts[i]);
    Require(it != texts_.end(), "internal: text \"" + texts[i] + "\" was not encoded beforehand");
    out.row(static_cast<Eigen::Index>(i)) = rows_.row(it - texts_.begin());
  }
  return out;
}

std::shared_ptr<PyTextEncoder> EncoderArg(const py::handle& obj, const char* name) {
  if (py::isinstance<PyTextEncoder>(obj)) return obj.cast<std::shared_ptr<PyTextEncoder>>();
  if (obj.is_none() || !PyCallable_Check(obj.ptr()))
    throw py::type_error(std::string(name) + ": expected a callable (str -> embedding) or a robohop.TextEncoder, got " +
                         TypeName(obj));
  return std::make_shared<PyTextEncoder>(py::reinterpret_borrow<py::object>(obj), false);
}

void CheckClipDim(const TopologicalMap& map, long dim, const char* name) {
  Require(map.clip.has_value(), "the map has no CLIP vectors (Map.set_clip, or build it with --clip-model)");
  if (dim != map.clip->cols())
    throw py::value_error(std::string(name) + ": " + std::to_string(dim) +
                          "-dimensional text embeddings, the map's CLIP vectors have " +
                          std::to_string(map.clip->cols()) + " dimensions");
}

std::vector<bool> ExcludeArg(const py::handle& obj, const char* name, std::size_t num_nodes) {
  if (obj.is_none()) return {};
  const py::array a = py::module_::import("numpy").attr("asarray")(obj);
  if (a.dtype().kind() != 'b')
    throw py::type_error(std::string(name) + ": expected a bool array (one flag per node), got dtype " +
                         std::string(py::str(a.dtype())));
  if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != num_nodes)
    throw py::value_error(std::string(name) + ": expected shape (" + std::to_string(num_nodes) + ",), got " + ShapeOf(a));
  const auto c = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(a);
  return std::vector<bool>(c.data(), c.data() + c.size());
}

void BindQueries(py::module_& m) {
  py::class_<PyTextEncoder, std::shared_ptr<PyTextEncoder>>(m, "TextEncoder", R"doc(
The text side of CLIP queries: your own text encoder, a Python callable.

    import clip, torch                                   # your PyTorch CLIP
    model, _ = clip.load("ViT-B/32")
    def encode(texts):                                   # list[str] -> (N, D)
        with torch.no_grad():
            return model.encode_text(clip.tokenize(texts)).float().cpu().numpy()
    encoder = robohop.TextEncoder(encode, batched=True)
    nodes, scores = robohop.rank_nodes(m, "a red chair", encoder)

batched=False (default): fn(str) -> (D,) or (1, D), one call per text;
batched=True: fn(list[str]) -> (N, D), one call per request. Results may be
anything numpy.asarray converts to a float array (numpy, a CPU tensor); rows
are l2-normalized here. Any callable passed as `encoder` elsewhere is wrapped
as TextEncoder(fn). Exceptions raised by fn propagate unchanged.)doc")
      .def(py::init([](const py::object& fn, bool batched) {
             if (!PyCallable_Check(fn.ptr())) throw py::type_error("fn: expected a callable, got " + TypeName(fn));
             return std::make_shared<PyTextEncoder>(fn, batched);
           }),
           py::arg("fn"), py::kw_only(), py::arg("batched") = false,
           "TextEncoder(fn, *, batched=False): fn(str) -> (D,) embedding, or fn(list[str]) -> (N, D) when batched.")
      .def(
          "encode",
          [](PyTextEncoder& e, const py::object& texts) {
            std::vector<std::string> v;
            if (py::isinstance<py::str>(texts)) v.push_back(texts.cast<std::string>());
            else
              for (const py::handle t : py::iter(texts)) {
                if (!py::isinstance<py::str>(t)) throw py::type_error("texts: expected str items, got " + TypeName(t));
                v.push_back(t.cast<std::string>());
              }
            if (v.empty()) throw py::value_error("texts: no texts given");
            return MatrixCopy(e.Encode(v));
          },
          py::arg("texts"), "(N, D) float32, rows l2-normalized: the embeddings of a str or a sequence of str.")
      .def_property_readonly("dim", [](const PyTextEncoder& e) -> py::object {
        return e.Dim() > 0 ? py::object(py::int_(e.Dim())) : py::none();
      }, "Embedding width, known after the first call (None before).")
      .def_property_readonly("batched", &PyTextEncoder::batched, "Whether fn takes a list of texts.")
      .def_property_readonly("fn", &PyTextEncoder::fn, "The wrapped callable.");

  m.def(
      "rank_nodes",
      [](const MapPtr& map, const py::object& query, const py::object& encoder, int top_k, const py::object& exclude) {
        if (!map) throw py::type_error("map: expected a robohop.Map");
        if (top_k < 0) throw py::value_error("top_k: must be >= 0, got " + std::to_string(top_k));
        const Vector q = QueryArg(query, encoder, "query");
        CheckClipDim(*map, q.size(), py::isinstance<py::str>(query) ? "encoder" : "query");
        const std::vector<bool> ex = ExcludeArg(exclude, "exclude", map->NumNodes());
        std::vector<NodeScore> r;
        {
          py::gil_scoped_release release;
          std::shared_lock lock(ClipMutex());
          r = RankNodes(*map, q, top_k, ex.empty() ? nullptr : &ex);
        }
        return py::make_tuple(NodeArray(r), ScoreArray(r));
      },
      py::arg("map"), py::arg("query"), py::arg("encoder") = py::none(), py::kw_only(), py::arg("top_k") = 5,
      py::arg("exclude") = py::none(),
      R"doc(rank_nodes(map, query, encoder=None, *, top_k=5, exclude=None) -> (nodes, scores)

The top_k nodes whose CLIP vectors (Map.clip) are most similar (cosine) to
`query`: a text (encoded by `encoder`, a callable or robohop.TextEncoder) or
a 1-D embedding. Best first, ties by lower node id; exclude: (N,) bool of
nodes to skip (e.g. flag_stuff's). nodes (K,) int64, scores (K,) float32.)doc");

  m.def(
      "flag_stuff",
      [](const MapPtr& map, const py::object& encoder, std::optional<std::vector<std::string>> labels,
         std::optional<std::vector<std::string>> thing_labels) {
        if (!map) throw py::type_error("map: expected a robohop.Map");
        StuffOptions o;
        if (labels) o.labels = *labels;
        if (thing_labels) o.thing_labels = *thing_labels;
        std::string error;
        if (!o.IsValid(&error)) throw py::value_error("invalid stuff option: " + error);
        std::vector<std::string> texts = o.labels;
        texts.insert(texts.end(), o.thing_labels.begin(), o.thing_labels.end());
        Matrix e = EncoderArg(encoder, "encoder")->Encode(texts);
        CheckClipDim(*map, e.cols(), "encoder");
        PreparedEncoder prepared(texts, std::move(e));
        std::vector<bool> flags;
        {
          py::gil_scoped_release release;
          std::shared_lock lock(ClipMutex());
          flags = FlagStuff(*map, prepared, o);
        }
        py::array_t<bool> out(static_cast<py::ssize_t>(flags.size()));
        for (std::size_t i = 0; i < flags.size(); ++i) out.mutable_data()[i] = flags[i];
        return out;
      },
      py::arg("map"), py::arg("encoder"), py::kw_only(), py::arg("labels") = py::none(),
      py::arg("thing_labels") = py::none(),
      R"doc(flag_stuff(map, encoder, *, labels=None, thing_labels=None) -> (N,) bool

Stuff removal before object queries: True for nodes whose CLIP vector best
matches one of `labels` (default floor, ceiling, wall) rather than one of
`thing_labels` (default object). Pass the result as `exclude`.)doc");

  m.def(
      "select_relational",
      [](const MapPtr& map, const py::object& target, const py::object& reference, const py::object& encoder,
         const py::object& planner, int top_k, const py::object& exclude) {
        if (!map) throw py::type_error("map: expected a robohop.Map");
        if (top_k < 1) throw py::value_error("top_k: must be >= 1, got " + std::to_string(top_k));
        Vector t, r;
        if (py::isinstance<py::str>(target) && py::isinstance<py::str>(reference) && !encoder.is_none()) {
          // Both texts in one encoder call, as `robohop query` does.
          const Matrix e = EncoderArg(encoder, "encoder")->Encode({target.cast<std::string>(), reference.cast<std::string>()});
          t = e.row(0).transpose();
          r = e.row(1).transpose();
        } else {
          t = QueryArg(target, encoder, "target");
          r = QueryArg(reference, encoder, "reference");
        }
        CheckClipDim(*map, t.size(), py::isinstance<py::str>(target) ? "encoder" : "target");
        CheckClipDim(*map, r.size(), py::isinstance<py::str>(reference) ? "encoder" : "reference");
        const std::vector<bool> ex = ExcludeArg(exclude, "exclude", map->NumNodes());
        const PyPlanner* given = nullptr;
        if (!planner.is_none()) {
          if (!py::isinstance<PyPlanner>(planner))
            throw py::type_error("planner: expected a robohop.Planner, got " + TypeName(planner));
          given = &planner.cast<const PyPlanner&>();
          if (given->map != map) throw py::value_error("planner: built on another map");
        }
        RelationalResult res;
        {
          py::gil_scoped_release release;
          std::optional<Planner> own;
          if (!given) own.emplace(*map, PlanMode::kIntraDt);
          std::shared_lock lock(ClipMutex());
          res = SelectRelational(*map, given ? *given->planner : *own, t, r, top_k, ex.empty() ? nullptr : &ex);
        }
        py::dict d;
        d["found"] = res.found;
        d["target"] = IdOrNone(res.target);
        d["reference"] = IdOrNone(res.reference);
        d["path_cost"] = res.path_cost;
        std::vector<std::int64_t> path;
        for (NodeId n : res.path) path.push_back(n.value);
        d["path"] = OwnedArray<std::int64_t>(std::move(path));
        d["target_candidates"] = ScoreList(res.target_candidates);
        d["reference_candidates"] = ScoreList(res.reference_candidates);
        return d;
      },
      py::arg("map"), py::arg("target"), py::arg("reference"), py::arg("encoder") = py::none(), py::kw_only(),
      py::arg("planner") = py::none(), py::arg("top_k") = 3, py::arg("exclude") = py::none(),
      R"doc(select_relational(map, target, reference, encoder=None, *, planner=None, top_k=3, exclude=None) -> dict

"The closest <target> to <reference>": the top_k CLIP candidates of each
(texts encoded by `encoder`, or 1-D embeddings), joined by the cheapest
segment-level path; the target with the cheapest path wins (ties: higher
score). planner: a robohop.Planner on this map (default: a new intra-dt one
per call). Keys: found, target, reference (node ids or None), path_cost,
path ((K,) int64, target .. reference), target_candidates and
reference_candidates ([(node, score)], best first).)doc");

  py::class_<PyQueryAnswer>(m, "QueryAnswer", R"doc(
The answer of robohop.query, as `robohop query` gives it: kind "text" (the
ranked nodes, `results`) or "relational" (target and reference candidates,
the chosen target near a reference, the path between them). to_dict() is the
CLI's `query --json` object.)doc")
      .def_property_readonly("kind", [](const PyQueryAnswer& a) { return fields::NameOf(a.answer.kind); },
                             "\"text\" or \"relational\".")
      .def_property_readonly("query", [](const PyQueryAnswer& a) { return a.answer.query; }, "The query text.")
      .def_property_readonly("parser", [](const PyQueryAnswer& a) -> py::object {
        return a.relational() ? py::object(py::str(fields::NameOf(a.answer.parser))) : py::none();
      }, "Relational: \"built-in\" or \"llm\"; None for a text query.")
      .def_property_readonly("warning", [](const PyQueryAnswer& a) -> py::object {
        return a.answer.warning.empty() ? py::none() : py::object(py::str(a.answer.warning));
      }, "Why an LLM parse fell back (None when it did not).")
      .def_property_readonly("results", [](const PyQueryAnswer& a) { return ScoreList(a.answer.results); },
                             "Text: [(node, score)], best first ([] for a relational query).")
      .def_property_readonly("target", [](const PyQueryAnswer& a) -> py::object {
        return a.relational() ? py::object(py::str(a.answer.relational.target)) : py::none();
      }, "Relational: the target text (None for a text query).")
      .def_property_readonly("reference", [](const PyQueryAnswer& a) -> py::object {
        return a.relational() ? py::object(py::str(a.answer.relational.reference)) : py::none();
      }, "Relational: the reference text (None for a text query).")
      .def_property_readonly("target_candidates", [](const PyQueryAnswer& a) {
        return ScoreList(a.answer.search.target_candidates);
      }, "Relational: [(node, score)], best first.")
      .def_property_readonly("reference_candidates", [](const PyQueryAnswer& a) {
        return ScoreList(a.answer.search.reference_candidates);
      }, "Relational: [(node, score)], best first.")
      .def_property_readonly("found", [](const PyQueryAnswer& a) { return a.answer.search.found; },
                             "Relational: whether a target candidate reaches a reference candidate.")
      .def_property_readonly("chosen_target", [](const PyQueryAnswer& a) { return IdOrNone(a.answer.search.target); },
                             "Relational: the chosen target node (None when not found).")
      .def_property_readonly("chosen_reference", [](const PyQueryAnswer& a) {
        return IdOrNone(a.answer.search.reference);
      }, "Relational: the reference node its path ends at (None when not found).")
      .def_property_readonly("path_cost", [](const PyQueryAnswer& a) { return a.answer.search.path_cost; },
                             "Relational: intra-image hops from the chosen target to its reference.")
      .def_property_readonly("path", [](const PyQueryAnswer& a) {
        std::vector<std::int64_t> path;
        for (NodeId n : a.answer.search.path) path.push_back(n.value);
        return OwnedArray<std::int64_t>(std::move(path));
      }, "Relational: (K,) int64 node ids, chosen target .. reference.")
      .def("to_dict", [](const PyQueryAnswer& a) {
        return JsonToPython(report::QueryJson(*a.map, a.answer).dump());
      }, "The answer as `robohop query --json` writes it (\"map\": map_name; \"clip_model\": \"\", your encoder).")
      .def("__repr__", [](const PyQueryAnswer& a) {
        const QueryAnswer& q = a.answer;
        if (!a.relational())
          return "<robohop.QueryAnswer text \"" + q.query + "\": " + std::to_string(q.results.size()) + " nodes>";
        return "<robohop.QueryAnswer relational target \"" + q.relational.target + "\" reference \"" +
               q.relational.reference + "\"" +
               (q.search.found ? ": node " + std::to_string(q.search.target.value) : ": not found") + ">";
      });

  m.def(
      "query",
      [](const MapPtr& map, const std::string& text, const py::object& encoder, int top, int candidates, bool plain,
         bool include_stuff, const std::string& llm_url, const std::string& llm_model, double llm_timeout_s,
         const std::string& map_name) {
        QueryRequest r;
        r.text = text;
        r.top = top;
        r.candidates = candidates;
        r.plain = plain;
        r.llm.url = llm_url;
        r.llm.model = llm_model;
        r.llm.timeout_s = llm_timeout_s;
        return Query(map, encoder, r, include_stuff, map_name);
      },
      py::arg("map"), py::arg("text"), py::arg("encoder"), py::kw_only(), py::arg("top") = QueryRequest{}.top,
      py::arg("candidates") = QueryRequest{}.candidates, py::arg("plain") = false, py::arg("include_stuff") = false,
      py::arg("llm_url") = "", py::arg("llm_model") = QueryRequest{}.llm.model,
      py::arg("llm_timeout_s") = QueryRequest{}.llm.timeout_s, py::arg("map_name") = "",
      R"doc(query(map, text, encoder, *, top=5, candidates=3, plain=False, include_stuff=False,
      llm_url="", llm_model="gpt-4o-mini", llm_timeout_s=20.0, map_name="") -> QueryAnswer

`robohop query` with your own text encoder (a callable or robohop.TextEncoder):
a plain text ranks the map's nodes by CLIP cosine (top of them); a relational
sentence ("the closest red box to the blue box") is parsed (built-in parser,
or llm_url, an OpenAI-compatible endpoint, falling back to it with a
warning), takes `candidates` nodes of target and reference each and picks the
target joined to a reference by the shortest path. plain: never relational.
Nodes the map flags as stuff (built with --flag-stuff) are skipped unless
include_stuff, flagged with your encoder as the CLI does with its own.
map_name: reported as "map" by to_dict().)doc");

  m.def(
      "parse_relational",
      [](const std::string& sentence) -> py::object {
        const std::optional<RelationalQuery> q = ParseRelational(sentence);
        return q ? py::object(py::make_tuple(q->target, q->reference)) : py::none();
      },
      py::arg("sentence"),
      "parse_relational(sentence) -> (target, reference) or None: the built-in English parser of\n"
      "relational requests (\"find the closest chair to the window\" -> ('chair', 'window')).");
}

}  // namespace robohop::python
