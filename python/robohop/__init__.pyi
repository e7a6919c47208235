# Type stubs of the robohop package (the _robohop extension re-exported).
from os import PathLike
from types import ModuleType
from typing import Any, Callable, Iterable, Optional, Sequence, Tuple, TypedDict, Union, Unpack

import numpy as np
import numpy.typing as npt

from . import sim as sim

__version__: str
INTRA: int
INTER: int

_Path = Union[str, PathLike[str]]
_Nodes = Union[int, Sequence[int], npt.NDArray[np.integer]]
_Image = npt.NDArray[np.uint8]
_Embedding = npt.NDArray[np.floating]
# A text encoder: a robohop.TextEncoder, or any callable str -> (D,) / (1, D) float array.
_Encoder = Union["TextEncoder", Callable[[str], Any]]

class Error(RuntimeError):
    """robohop::Error: bad input at the library boundary; the message names the file or option."""

class Map:
    """A segment-based topological map (frames, nodes, descriptors, edges)."""
    @staticmethod
    def load(path: _Path, *, masks: bool = True, vectors: bool = True) -> Map: ...
    def save(self, path: _Path, *, overwrite: bool = True) -> None: ...
    @property
    def num_frames(self) -> int: ...
    @property
    def num_nodes(self) -> int: ...
    @property
    def num_edges(self) -> int: ...
    @property
    def node_frame(self) -> npt.NDArray[np.uint32]: ...
    @property
    def node_segment(self) -> npt.NDArray[np.uint32]: ...
    @property
    def centroid_x(self) -> npt.NDArray[np.float32]: ...
    @property
    def centroid_y(self) -> npt.NDArray[np.float32]: ...
    @property
    def area(self) -> npt.NDArray[np.int64]: ...
    @property
    def descriptors(self) -> npt.NDArray[np.float32]:
        """(N, D) read-only view of the map's memory (no copy)."""
    @property
    def clip(self) -> Optional[npt.NDArray[np.float32]]:
        """(N, C) copy of the per-node CLIP vectors, or None."""
    def set_clip(self, clip: Optional[npt.NDArray[np.floating]]) -> None:
        """Sets (N, C) float32 CLIP vectors, one row per node (None removes them)."""
    @property
    def edges(self) -> npt.NDArray[np.int64]:
        """(E, 2) source < target."""
    @property
    def edge_types(self) -> npt.NDArray[np.uint8]: ...
    @property
    def edge_weights(self) -> npt.NDArray[np.int32]: ...
    @property
    def edge_similarities(self) -> npt.NDArray[np.float32]: ...
    def mask(self, node: int) -> npt.NDArray[np.bool_]: ...
    def nodes_of_frame(self, frame: int) -> npt.NDArray[np.int64]: ...
    def node_of(self, frame: int, segment: int) -> int: ...
    def frame_size(self, frame: int = 0) -> Tuple[int, int]: ...
    @property
    def frame_paths(self) -> list[str]: ...
    @property
    def descriptor_name(self) -> str: ...
    @property
    def build_options(self) -> dict[str, Any]: ...
    def summary(self) -> dict[str, Any]: ...
    @property
    def sessions(self) -> list[dict[str, Any]]:
        """The traversals: id, name, created, source, first_frame, frames, first_node, nodes,
        descriptor_name, descriptor_dim (summary()['sessions']) and build_options."""
    def key_of(self, node: int) -> dict[str, Any]:
        """The node's stable key {'session': id, 'index': index in the session}."""
    def node_of_key(self, session: str, index: int) -> int: ...
    def validate(self) -> None: ...

class _MapOptions(TypedDict, total=False):
    """The keywords of MapBuilder and build_map: each map build option by its declared name with
    '.' -> '_' (robohop.map_options() lists them with type, default, range and doc), then the older
    names they take too, then device and resize (test_options.py holds this stub to them)."""
    segmenter_method: str
    segmenter_model_dir: str
    segmenter_device: str
    segmenter_sam_points_per_side: int
    segmenter_sam_points_per_batch: int
    segmenter_sam_pred_iou_thresh: float
    segmenter_sam_stability_score_thresh: float
    segmenter_sam_stability_score_offset: float
    segmenter_sam_mask_threshold: float
    segmenter_sam_box_nms_thresh: float
    segmenter_sam_crop_n_layers: int
    segmenter_sam_crop_nms_thresh: float
    segmenter_sam_crop_overlap_ratio: float
    segmenter_sam_crop_n_points_downscale_factor: int
    segmenter_sam_min_mask_region_area: int
    segmenter_fastsam_confidence: float
    segmenter_fastsam_iou: float
    segmenter_fastsam_image_size: int
    segmenter_fastsam_max_detections: int
    segmenter_min_area_fraction: float
    segmenter_felzenszwalb_k: float
    segmenter_felzenszwalb_sigma: float
    segmenter_felzenszwalb_min_size: int
    segmenter_felzenszwalb_sliver_fraction: float
    segmenter_masks_dir: str
    describer_method: str
    describer_model_dir: str
    describer_device: str
    describer_descriptors_dir: str
    graph_intra_mode: str
    graph_inter_window: int
    graph_inter_threshold: float
    graph_fallback_edge: bool
    graph_close_loop: bool
    graph_associate_all: bool
    graph_association: str
    clip_model_dir: str
    clip_device: str
    clip_stuff: str
    clip_stuff_labels: list[str]
    clip_thing_labels: list[str]
    keypoints_method: str
    keypoints_max_keypoints: int
    keypoints_ratio: float
    keypoints_mutual: bool
    keypoints_model: str
    keypoints_ransac_px: float
    keypoints_ransac_confidence: float
    keypoints_min_inliers: int
    keypoints_min_shared: int
    keypoints_min_score: float
    processing_width: int
    size_policy: str
    exposure_percentile: float
    exposure_level: float
    normalize_photometry: bool
    model_input: str
    session_name: str
    descriptor_storage: str
    device: str
    resize: bool
    segmenter: str  # segmenter_method
    segmenter_model: str  # segmenter_model_dir
    sam_points_per_side: int  # segmenter_sam_points_per_side
    sam_points_per_batch: int  # segmenter_sam_points_per_batch
    sam_pred_iou_thresh: float  # segmenter_sam_pred_iou_thresh
    sam_stability_thresh: float  # segmenter_sam_stability_score_thresh
    sam_box_nms: float  # segmenter_sam_box_nms_thresh
    sam_crop_layers: int  # segmenter_sam_crop_n_layers
    sam_min_region_area: int  # segmenter_sam_min_mask_region_area
    fastsam_conf: float  # segmenter_fastsam_confidence
    fastsam_iou: float  # segmenter_fastsam_iou
    fastsam_imgsz: int  # segmenter_fastsam_image_size
    min_area: float  # segmenter_min_area_fraction
    felzenszwalb_k: float  # segmenter_felzenszwalb_k
    felzenszwalb_sigma: float  # segmenter_felzenszwalb_sigma
    felzenszwalb_min_size: int  # segmenter_felzenszwalb_min_size
    masks: str  # segmenter_masks_dir
    masks_dir: str  # segmenter_masks_dir
    descriptor: str  # describer_method
    describer_model: str  # describer_model_dir
    descriptors: str  # describer_descriptors_dir
    descriptors_dir: str  # describer_descriptors_dir
    intra: str  # graph_intra_mode
    window: int  # graph_inter_window
    threshold: float  # graph_inter_threshold
    fallback: bool  # graph_fallback_edge
    close_loop: bool  # graph_close_loop
    associate_all: bool  # graph_associate_all
    association: str  # graph_association
    clip_model: str  # clip_model_dir
    stuff_labels: list[str]  # clip_stuff_labels
    thing_labels: list[str]  # clip_thing_labels
    keypoints: str  # keypoints_method
    max_keypoints: int  # keypoints_max_keypoints
    keypoint_ratio: float  # keypoints_ratio
    keypoint_model: str  # keypoints_model
    ransac_px: float  # keypoints_ransac_px
    min_inliers: int  # keypoints_min_inliers
    min_shared: int  # keypoints_min_shared
    min_link_score: float  # keypoints_min_score
    width: int  # processing_width

class MapBuilder:
    """Builds a map from images in memory; options named like `robohop map`'s flags."""
    def __init__(self, **options: Unpack[_MapOptions]) -> None: ...
    def add_frame(
        self,
        image: _Image,
        masks: Optional[npt.NDArray[Any]] = None,
        descriptors: Optional[npt.NDArray[np.floating]] = None,
        *,
        rgb: bool = False,
        path: str = "",
    ) -> int: ...
    @property
    def num_frames(self) -> int: ...
    @property
    def options(self) -> dict[str, Any]: ...
    def build(self) -> Map: ...

def build_map(paths: Union[_Path, Iterable[_Path]], **options: Unpack[_MapOptions]) -> Map: ...
def map_options() -> list[dict[str, Any]]:
    """Every keyword of MapBuilder and build_map: name, aliases, field, type, default, range, unit, doc."""
def localizer_options() -> list[dict[str, Any]]:
    """Every keyword of Localizer, as map_options()."""
def merge(maps: Iterable[Union[Map, _Path]], **options: Any) -> Map:
    """`robohop merge` in-process: the maps' sessions appended in order, each linked to those before it."""
def merge_options() -> list[dict[str, Any]]:
    """Every keyword of merge, as map_options()."""

class PlanResult:
    @property
    def status(self) -> str: ...
    @property
    def found(self) -> bool: ...
    def __bool__(self) -> bool: ...
    @property
    def cost(self) -> int: ...
    @property
    def nodes(self) -> npt.NDArray[np.int64]: ...
    @property
    def edges(self) -> list[Tuple[int, int, str, int]]: ...
    @property
    def tracks(self) -> list[Tuple[int, int]]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...

class Planner:
    def __init__(self, map: Map, mode: str = "intra-dt", *, da_all_window: int = 3) -> None: ...
    @property
    def mode(self) -> str: ...
    def plan(self, sources: _Nodes, targets: _Nodes) -> PlanResult: ...
    def distances_to(self, goals: _Nodes) -> npt.NDArray[np.int32]: ...
    def nodes_of_frame(self, frame: int) -> npt.NDArray[np.int64]: ...

class Localizer:
    def __init__(self, map: Map, *, layers: int = 2, match_threshold: Optional[float] = None,
                 query_sequence: bool = False, verify_frames: int = 0, index_method: str = "auto",
                 index_nprobe: int = 16, index_ef_search: int = 128, index_auto_threshold_nodes: int = 50000,
                 index_stored: str = "use", threshold: Optional[float] = None, sequence: bool = False,
                 index: str = "auto", nprobe: int = 16, ef_search: int = 128) -> None:
        """The keywords are the localizer options as declared (LocalizerOptions::Describe, the
        names of `robohop localize`'s flags): layers [0, 8]; match_threshold (or threshold) [-1, 1],
        None: the map's descriptor's default; query_sequence (or sequence); verify_frames [0, 100]
        (a map with keypoints); the whole-map retrieval index (issue 28): index_method (or index)
        auto, exact or a FAISS factory string, index_nprobe (or nprobe), index_ef_search (or
        ef_search), index_auto_threshold_nodes, index_stored use|require|ignore (the index
        `robohop index` stored in the file a Map.load()ed map came from). An unknown keyword
        raises TypeError listing them."""
    @property
    def index(self) -> dict[str, Any]:
        """{'method': 'exact' or the FAISS factory searched, 'stored': from the map file}."""
    @property
    def threshold(self) -> float: ...
    @property
    def layers(self) -> int: ...
    def localize_files(self, paths: Union[_Path, Iterable[_Path]], *, resize: bool = False) -> list[dict[str, Any]]: ...
    def localize(
        self,
        image: _Image,
        masks: Optional[npt.NDArray[Any]] = None,
        descriptors: Optional[npt.NDArray[np.floating]] = None,
        *,
        rgb: bool = False,
        resize: bool = False,
    ) -> dict[str, Any]: ...

class NavigationMap:
    def __init__(self, map: Map, *, layers: int = 2, stuff_area_fraction: float = 0.1,
                 stuff_width_fraction: float = 0.6, retriangulate: bool = False, drop_stale: bool = True,
                 cross_session_min_inliers: int = 0, cross_session_support: int = 1) -> None:
        """The keywords are the navigation map options as declared (navigation::NavigationMapOptions,
        `robohop options`; test_options.py holds this stub to them): layers [0, 8], Eq. 2
        aggregation layers; stuff_area_fraction, stuff_width_fraction (0, 1], nodes covering more
        of their image, or wider, are stuff (left out of the planning graph); retriangulate, the
        planning graph's intra edges are each frame's Delaunay over its non-stuff nodes (else the
        map's own, stuff's edges dropped); drop_stale, nodes a newer session marked stale are left
        out of the planning graph; cross_session_min_inliers [0, 100000], cross_session_support
        [0, 1000] frames, the cross-session edges the planning graph keeps (those whose frame pair
        rests on that many verified matches, and has another linked pair within that many frames in
        both sessions; 0: off). An unknown keyword raises TypeError listing them."""
    @property
    def map(self) -> Map: ...
    @property
    def layers(self) -> int: ...
    @property
    def stuff(self) -> npt.NDArray[np.bool_]: ...

class NavigationStep:
    @property
    def v(self) -> float: ...
    @property
    def omega(self) -> float: ...
    @property
    def state(self) -> str: ...
    @property
    def reason(self) -> str: ...
    @property
    def final(self) -> bool: ...
    @property
    def step(self) -> int: ...
    @property
    def matches(self) -> int: ...
    @property
    def matched_nodes(self) -> npt.NDArray[np.int64]: ...
    @property
    def path_length(self) -> int: ...
    @property
    def localized_frame(self) -> Optional[int]: ...
    @property
    def target_node(self) -> Optional[int]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...

class Navigator:
    def __init__(self, map: Union[Map, NavigationMap], mode: str = "continuous", *,
                 start_threshold: Optional[float] = None, max_unlocalized_steps: int = 80,
                 controller: Optional[dict[str, Union[float, int, bool, None]]] = None,
                 layers: int = 2, stuff_area_fraction: float = 0.1, stuff_width_fraction: float = 0.6,
                 retriangulate: bool = False, drop_stale: bool = True, cross_session_min_inliers: int = 0,
                 cross_session_support: int = 1) -> None:
        """With a Map, the keywords after controller are NavigationMap's (the navigation map options as
        declared); with a NavigationMap they are its own and passing them raises TypeError."""
    @property
    def mode(self) -> str: ...
    def set_goal(self, goals: _Nodes) -> None: ...
    def set_goal_text(self, text: str, encoder: _Encoder, *, exclude: Optional[npt.NDArray[np.bool_]] = None) -> int:
        """Goal = the node whose CLIP vector best matches `text`; returns it."""
    def stop(self) -> None: ...
    @property
    def goals(self) -> npt.NDArray[np.int64]: ...
    @property
    def plan(self) -> npt.NDArray[np.int64]: ...
    def step(self, image_or_masks: npt.NDArray[Any], descriptors: Optional[npt.NDArray[np.floating]] = None,
             *, rgb: bool = False) -> NavigationStep:
        """step(image, *, rgb=False) or step(masks, descriptors)."""

def controller_option_names() -> list[str]:
    """The names Navigator(controller={...}) accepts, sorted."""

def controller_options() -> list[dict[str, Any]]:
    """Every controller option: name, aliases, field, type, default, range, unit, doc (as `robohop options`)."""

class TextEncoder:
    """Your own CLIP text encoder: fn(str) -> (D,), or fn(list[str]) -> (N, D) when batched."""
    def __init__(self, fn: Callable[..., Any], *, batched: bool = False) -> None: ...
    def encode(self, texts: Union[str, Sequence[str]]) -> npt.NDArray[np.float32]: ...
    @property
    def dim(self) -> Optional[int]: ...
    @property
    def batched(self) -> bool: ...
    @property
    def fn(self) -> Callable[..., Any]: ...

class QueryAnswer:
    """robohop.query's answer, as `robohop query`: to_dict() is its `query --json` object."""
    kind: str
    query: str
    parser: Optional[str]
    warning: Optional[str]
    results: list[Tuple[int, float]]
    target: Optional[str]
    reference: Optional[str]
    target_candidates: list[Tuple[int, float]]
    reference_candidates: list[Tuple[int, float]]
    found: bool
    chosen_target: Optional[int]
    chosen_reference: Optional[int]
    path_cost: int
    path: npt.NDArray[np.int64]
    def to_dict(self) -> dict[str, Any]: ...

def query(map: Map, text: str, encoder: _Encoder, *, top: int = 5, candidates: int = 3, plain: bool = False,
          include_stuff: bool = False, llm_url: str = "", llm_model: str = "gpt-4o-mini",
          llm_timeout_s: float = 20.0, map_name: str = "") -> QueryAnswer:
    """`robohop query` with your encoder: a plain text ranked, or a relational sentence searched."""

def rank_nodes(map: Map, query: Union[str, _Embedding], encoder: Optional[_Encoder] = None, *, top_k: int = 5,
               exclude: Optional[npt.NDArray[np.bool_]] = None
               ) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.float32]]:
    """(nodes, scores): the top_k nodes by cosine of their CLIP vectors with the query."""
def flag_stuff(map: Map, encoder: _Encoder, *, labels: Optional[Sequence[str]] = None,
               thing_labels: Optional[Sequence[str]] = None) -> npt.NDArray[np.bool_]: ...
def select_relational(map: Map, target: Union[str, _Embedding], reference: Union[str, _Embedding],
                      encoder: Optional[_Encoder] = None, *, planner: Optional[Planner] = None, top_k: int = 3,
                      exclude: Optional[npt.NDArray[np.bool_]] = None) -> dict[str, Any]:
    """found, target, reference, path_cost, path, target_candidates, reference_candidates."""
def parse_relational(sentence: str) -> Optional[Tuple[str, str]]: ...

def read_image(path: _Path, *, rgb: bool = False) -> _Image: ...
def write_image(path: _Path, image: _Image, *, rgb: bool = False) -> None: ...
