"""Issue 24's Python defects, each a test written before its fix: build options
that record the caller's masks and descriptors, Map.save / node_of messages,
option and image-size validation."""
import json
import resource
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import robohop
from conftest import cli_path

DIM = 24


@pytest.fixture(scope="module")
def images():
    return robohop.sim.demo_sequence(6)


def grid_labels(h, w, i):
    """12 blocks of a 3 x 4 grid, shifted by 8 px per frame (as test_map)."""
    return (np.arange(h)[:, None] * 3 // h) * 4 + ((np.arange(w)[None, :] + 8 * i) % w) * 4 // w


def own_descriptors(rng):
    return rng.normal(size=(12, DIM)).astype(np.float32) + np.eye(12, DIM, dtype=np.float32) * 5


@pytest.fixture(scope="module")
def own_map(images):
    """A map of 4 frames with the caller's masks and 24-dim descriptors, and
    what each frame was given: (map, [(masks, descriptors)])."""
    rng = np.random.default_rng(7)
    builder = robohop.MapBuilder(threshold=0.5)
    given = []
    h, w = images[0].shape[:2]
    for i, image in enumerate(images[:4]):
        labels = grid_labels(h, w, i)
        masks, desc = np.stack([labels == k for k in range(12)]), own_descriptors(rng)
        assert builder.add_frame(image, masks=masks, descriptors=desc) == 12
        given.append((masks, desc))
    return builder.build(), given, builder.options


# Item 1: the build options record what was used, not felzenszwalb / classical.
def test_build_options_record_the_callers_masks_and_descriptors(own_map, images, tmp_path):
    m, given, builder_options = own_map
    assert builder_options["segmenter"]["method"] == "caller-masks"
    assert builder_options["describer"]["method"] == "caller-descriptors"
    assert m.build_options["segmenter"]["method"] == "caller-masks"
    assert m.build_options["describer"]["method"] == "caller-descriptors"
    assert m.descriptors.shape[1] == DIM
    m.save(tmp_path / "own.db")
    back = robohop.Map.load(tmp_path / "own.db")
    assert back.build_options == m.build_options

    # Masks alone: the describer that ran is recorded as it is.
    builder = robohop.MapBuilder()
    h, w = images[0].shape[:2]
    for i, image in enumerate(images[:2]):
        builder.add_frame(image, masks=grid_labels(h, w, i).astype(np.int32))
    options = builder.build().build_options
    assert (options["segmenter"]["method"], options["describer"]["method"]) == ("caller-masks", "classical")
    # Nothing of the caller's: as before.
    plain = robohop.MapBuilder()
    plain.add_frame(images[0])
    options = plain.build().build_options
    assert (options["segmenter"]["method"], options["describer"]["method"]) == ("felzenszwalb", "classical")
    # One map, one way of segmenting (else its options could not say which).
    with pytest.raises(ValueError, match="masks: every frame of a map must be segmented the same way"):
        builder.add_frame(images[2])


# Item 1: whatever reads the options back does not treat such a map as
# classical: it says what to give instead, and works when given it.
def test_a_map_of_the_callers_descriptors_is_not_redescribed(own_map, images):
    m, given, _ = own_map
    loc = robohop.Localizer(m, threshold=0.5)
    with pytest.raises(robohop.Error, match=r"^image: this map's frames were segmented by the caller "
                                            r"\(segmenter 'caller-masks'"):
        loc.localize(images[1])
    with pytest.raises(robohop.Error, match=r"^image: this map's descriptors came from the caller "
                                            r"\(describer 'caller-descriptors'"):
        loc.localize(images[1], given[1][0])
    r = loc.localize(images[1], given[1][0], given[1][1])
    assert r["frame"] == 1
    nav = robohop.Navigator(m)
    nav.set_goal(int(m.nodes_of_frame(0)[5]))  # a block of the unshifted grid: not stuff
    # (The navigator's own check may say it first: either way, what to call instead.)
    with pytest.raises(robohop.Error, match=r"Navigator\.step\(masks, descriptors\)"):
        nav.step(images[1])


def test_the_cli_reads_the_callers_options_back(own_map, images, tmp_path):
    if cli_path() is None:
        pytest.skip("the robohop CLI is not built (ROBOHOP_BIN)")
    m, _, _ = own_map
    path = tmp_path / "own.db"
    m.save(path)
    image = tmp_path / "query.png"
    robohop.write_image(image, images[1])
    info = subprocess.run([cli_path(), "info", path, "--json"], capture_output=True, text=True, timeout=60)
    assert info.returncode == 0, info.stderr
    options = json.loads(info.stdout)["build_options"]
    assert (options["segmenter"]["method"], options["describer"]["method"]) == ("caller-masks", "caller-descriptors")
    loc = subprocess.run([cli_path(), "localize", path, image], capture_output=True, text=True, timeout=60)
    assert loc.returncode == 1, loc.stderr
    assert f"{image}: this map's frames were segmented by the caller (segmenter 'caller-masks'" in loc.stderr
    append = subprocess.run([cli_path(), "map", image, "-o", path, "--append"], capture_output=True, text=True,
                            timeout=60)
    assert append.returncode == 1, append.stderr
    assert "cannot append image files to a map built with segmenter 'caller-masks'" in append.stderr
    assert robohop.Map.load(path).num_frames == m.num_frames


# Item 4.
def test_save_without_overwrite_says_the_file_exists(own_map, tmp_path):
    m, _, _ = own_map
    path = tmp_path / "m.db"
    m.save(path)
    before = path.read_bytes()
    # The message is the storage layer's (core/atomic_file): the path, that it exists, how to replace it.
    with pytest.raises(robohop.Error, match=r"m\.db'? exists.*overwrite=True") as raised:
        m.save(path, overwrite=False)
    assert "appeared" not in str(raised.value)
    assert path.read_bytes() == before
    m.save(path, overwrite=True)
    assert robohop.Map.load(path).num_nodes == m.num_nodes


def test_node_of_names_the_frame_and_segment_not_a_goal(own_map):
    m, _, _ = own_map
    assert m.node_of(1, 11) == int(m.nodes_of_frame(1)[11])
    for segment in (999, 12, -1):
        with pytest.raises(ValueError, match=rf"^segment: frame 1 has 12 segments \(0\.\.11\), got segment {segment}$"):
            m.node_of(1, segment)
    with pytest.raises(ValueError, match=r"^frame: frame 9 out of range"):
        m.node_of(9, 0)


# Item 15 (Python): options that JSON cannot carry are refused by name.
def test_map_options_name_the_option_and_the_rule():
    for value in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(ValueError, match=r"^threshold: must be a finite number, got (nan|inf|-inf)$"):
            robohop.MapBuilder(threshold=value)
        with pytest.raises(ValueError, match="^min_area: must be a finite number"):
            robohop.build_map([], min_area=value)
    for value in (2 ** 40, -2 ** 31 - 1, 2 ** 100):
        with pytest.raises(ValueError, match=rf"^window: must be a 32-bit int .*, got {value}$"):
            robohop.MapBuilder(window=value)
    with pytest.raises(ValueError, match="inter_threshold must be in"):
        robohop.MapBuilder(threshold=2.0)


LIMITED = textwrap.dedent("""
    import resource, sys
    import numpy as np
    import robohop
    def vm_bytes():
        for line in open("/proc/self/status"):
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    # Address space: what is mapped now and 1 GiB more (before the fix the
    # 100x1 array took 4.5 GB).
    limit = vm_bytes() + (1 << 30)
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    image = np.full((100, 1, 3), 128, np.uint8)
    builder = robohop.MapBuilder()
    for masks in (None, np.ones((1, 100, 1), bool)):
        try:
            builder.add_frame(image, masks=masks)
            print("accepted")
        except BaseException as e:
            print(type(e).__name__ + ": " + str(e))
""")


# Item 10 (Python): a 100x1 array is refused before anything of its processed
# size (320 x 32,000) is allocated.
def test_a_one_pixel_wide_array_is_refused_before_allocating():
    out = subprocess.run([sys.executable, "-c", LIMITED], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert len(lines) == 2, out.stdout
    for line in lines:
        assert line.startswith("ValueError: image: a 1x100 image is processed at 320x32000, over the frame limits "
                               "(at most 16384 pixels per side"), line


# Item 10 (CLI): `robohop map` on an 800-byte 1x200 PNG fails at once naming
# the file, within an address space far under the 8 GB it took.
def test_map_of_a_one_pixel_wide_png_fails_naming_the_file(tmp_path):
    if cli_path() is None:
        pytest.skip("the robohop CLI is not built (ROBOHOP_BIN)")
    image = tmp_path / "thin.png"
    robohop.write_image(image, np.full((200, 1, 3), 90, np.uint8))
    assert image.stat().st_size < 1000

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))

    out = subprocess.run([cli_path(), "map", image, "-o", tmp_path / "thin.db"], capture_output=True, text=True,
                         timeout=120, preexec_fn=limit)
    assert out.returncode == 1, (out.returncode, out.stderr)
    assert f"{image}: a 1x200 image is processed at 320x64000, over the frame limits" in out.stderr, out.stderr
    assert not (tmp_path / "thin.db").exists()
