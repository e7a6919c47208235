"""Issue 24's Python defects, each a test written before its fix: build options
that record the caller's masks and descriptors, Map.save / node_of messages,
option and image-size validation, shared objects under Python threads, and
the GIL released in long calls (checked by its mechanism, not by timings)."""
import json
import resource
import subprocess
import sys
import textwrap
import threading

import numpy as np
import pytest

import robohop

DIM = 24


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


def test_the_cli_reads_the_callers_options_back(own_map, images, tmp_path, cli_bin):
    m, _, _ = own_map
    path = tmp_path / "own.db"
    m.save(path)
    image = tmp_path / "query.png"
    robohop.write_image(image, images[1])
    info = subprocess.run([cli_bin, "info", path, "--json"], capture_output=True, text=True, timeout=60)
    assert info.returncode == 0, info.stderr
    options = json.loads(info.stdout)["build_options"]
    assert (options["segmenter"]["method"], options["describer"]["method"]) == ("caller-masks", "caller-descriptors")
    loc = subprocess.run([cli_bin, "localize", path, image], capture_output=True, text=True, timeout=60)
    assert loc.returncode == 1, loc.stderr
    assert f"{image}: this map's frames were segmented by the caller (segmenter 'caller-masks'" in loc.stderr
    append = subprocess.run([cli_bin, "map", image, "-o", path, "--append"], capture_output=True, text=True,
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
    with pytest.raises(ValueError, match=r"^threshold: must be in \[-1, 1\], got 2.0$"):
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
def test_map_of_a_one_pixel_wide_png_fails_naming_the_file(tmp_path, cli_bin):
    image = tmp_path / "thin.png"
    robohop.write_image(image, np.full((200, 1, 3), 90, np.uint8))
    assert image.stat().st_size < 1000

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))

    out = subprocess.run([cli_bin, "map", image, "-o", tmp_path / "thin.db"], capture_output=True, text=True,
                         timeout=120, preexec_fn=limit)
    assert out.returncode == 1, (out.returncode, out.stderr)
    assert f"{image}: a 1x200 image is processed at 320x64000, over the frame limits" in out.stderr, out.stderr
    assert not (tmp_path / "thin.db").exists()


def during(long_call, probe, attempts=20):
    """Runs long_call() on a second thread and probe() on this one while
    long_call is in flight. With a switch interval of 1000 s this thread gets
    the GIL only when the other one gives it up (releases it in a C++ call, or
    ends): if probe runs while long_call has not returned, long_call released
    the GIL. Returns probe's result (or the exception it raised), or None when
    no attempt caught long_call in flight."""
    for _ in range(attempts):
        done, errors = [], []

        def run():
            try:
                long_call()
            except BaseException as e:  # noqa: BLE001 - reported below
                errors.append(e)
            done.append(True)

        old = sys.getswitchinterval()
        sys.setswitchinterval(1000)
        try:
            t = threading.Thread(target=run)
            t.start()  # returns once the thread gave up the GIL
            in_flight = not done
            try:
                result = probe() if in_flight else None
            except Exception as e:  # noqa: BLE001 - returned
                result = e
        finally:
            sys.setswitchinterval(old)
        t.join()
        assert not errors, errors
        if in_flight:
            return result
    return None


# The README's "the GIL released in long calls": another thread runs while a
# large distances_to is in flight.
def test_the_gil_is_released_during_a_long_call():
    syn = robohop._robohop._bench.synthetic_map(20000, nodes_per_frame=50, dim=8)
    planner = robohop.Planner(syn)
    goals = planner.nodes_of_frame(10000)
    expected = planner.distances_to(goals)
    got = []
    assert during(lambda: got.append(planner.distances_to(goals)), lambda: "ran") == "ran"
    assert np.array_equal(got[0], expected)


# Item 7: one Localizer / MapBuilder / World shared by several threads gives
# what one thread gets (it crashed: the frame processor's workspace was used
# by two threads at once with the GIL released).
def hammer(threads, work):
    """Runs work(t) on `threads` threads at once; returns their results."""
    barrier = threading.Barrier(threads)
    results, errors = [None] * threads, []

    def run(t):
        try:
            barrier.wait()
            results[t] = work(t)
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    pool = [threading.Thread(target=run, args=(t,)) for t in range(threads)]
    for p in pool:
        p.start()
    for p in pool:
        p.join()
    assert not errors, errors
    return results


def test_one_localizer_shared_by_threads(small_map, images):
    loc = robohop.Localizer(small_map)
    expected = [loc.localize(image) for image in images]
    results = hammer(3, lambda t: [loc.localize(images[(t + k) % len(images)]) for k in range(15)])
    for t, got in enumerate(results):
        assert got == [expected[(t + k) % len(images)] for k in range(15)]


def test_one_map_builder_shared_by_threads(images):
    one = robohop.MapBuilder()
    for i, image in enumerate(images):
        one.add_frame(image, path=f"frame{i}")
    single = one.build()
    builder = robohop.MapBuilder()
    counts = hammer(3, lambda t: [builder.add_frame(images[(t + k) % len(images)], path=f"frame{(t + k) % len(images)}")
                                  for k in range(6)])
    for t, got in enumerate(counts):
        assert got == [len(single.nodes_of_frame((t + k) % len(images))) for k in range(6)]
    m = builder.build()
    assert m.num_frames == 18
    for f, path in enumerate(m.frame_paths):  # each frame's nodes as the single-threaded map's
        i = int(path[len("frame"):])
        ours, theirs = m.nodes_of_frame(f), single.nodes_of_frame(i)
        assert np.array_equal(m.area[ours], single.area[theirs])
        assert np.array_equal(m.descriptors[ours], single.descriptors[theirs])


def test_one_world_renders_for_threads():
    world = robohop.sim.World(seed=2, width=160, height=120)
    poses = [tuple(p) for p in world.teach_run()["poses"][:8]]
    expected = [world.render(p).bgr for p in poses]
    results = hammer(3, lambda t: [world.render(poses[(t + k) % len(poses)]).bgr for k in range(16)])
    for t, got in enumerate(results):
        for k, image in enumerate(got):
            assert np.array_equal(image, expected[(t + k) % len(poses)])


def test_one_planner_shared_by_threads(small_map):
    planner = robohop.Planner(small_map)
    goals = [int(n) for n in small_map.nodes_of_frame(5)]
    expected = planner.distances_to(goals)
    for got in hammer(3, lambda t: [planner.distances_to(goals) for _ in range(20)]):
        assert all(np.array_equal(d, expected) for d in got)


# Item 7: the Navigator is one episode's state and not thread-safe: a call
# while another is in flight raises RuntimeError instead of racing.
def test_concurrent_use_of_a_navigator_raises(small_map, images):
    nav = robohop.Navigator(small_map)
    nav.set_goal(int(small_map.nodes_of_frame(5)[0]))
    big = np.ascontiguousarray(np.tile(images[0], (4, 4, 1)))  # resized to the map's size in the step
    result = during(lambda: nav.step(big), lambda: nav.step(images[1]))
    assert isinstance(result, RuntimeError), result
    assert str(result).startswith("Navigator.step: another call on this object is in flight")
    for probe in (lambda: nav.goals, lambda: nav.stop(), lambda: nav.set_goal(0)):
        result = during(lambda: nav.step(big), probe)
        assert isinstance(result, RuntimeError) and "in flight" in str(result), result
    assert nav.step(images[1]).step > 0  # usable again once the other call is done
    # A call from inside its own call (an encoder's callback) is refused too.
    seen = []

    def encoder(text):
        try:
            nav.step(images[1])
        except RuntimeError as e:
            seen.append(str(e))
        return np.ones(8, np.float32)

    with pytest.raises(robohop.Error):  # the demo map has no CLIP vectors
        nav.set_goal_text("a chair", encoder)
    assert seen and seen[0].startswith("Navigator.step: another call on this object is in flight"), seen


def test_a_callback_inside_a_locked_call_is_refused_not_deadlocked(images):
    builder = robohop.MapBuilder()
    seen = []

    h, w = images[0].shape[:2]

    class Plane:  # a mask as a sequence of rows: numpy reads it while add_frame holds the builder
        def __len__(self):
            return h

        def __getitem__(self, row):
            if row >= h:
                raise IndexError(row)
            if row == 0:
                try:
                    builder.add_frame(images[1], masks=np.ones((1, h, w), bool))
                except RuntimeError as e:
                    seen.append(str(e))
            return [True] * w

    builder.add_frame(images[0], masks=[Plane()])
    assert seen and seen[0].startswith("MapBuilder.add_frame: called from inside a call on the same object"), seen
    assert builder.num_frames == 1


# Item 15 (Python's share): Localizer.localize stretched an image of another
# aspect ratio to the map's size, where `robohop localize` refuses it without
# --resize; one rule (RequireMapSize) for it and MapBuilder.add_frame.
def test_an_image_of_another_aspect_is_refused_unless_resize(small_map, images):
    loc = robohop.Localizer(small_map)
    wide = np.ascontiguousarray(images[2][60:180])  # 320x120: the map's frames are 320x240
    with pytest.raises(ValueError, match=r"^image: image is 320x120, which does not scale to the map's frame size "
                                         r"320x240 \(.*Localizer\.localize\(\.\.\., resize=True\) resizes it anyway\)$"):
        loc.localize(wide)
    assert loc.localize(wide, resize=True)["segments"] > 0
    twice = np.ascontiguousarray(np.repeat(np.repeat(images[2], 2, axis=0), 2, axis=1))
    assert loc.localize(twice)["frame"] == 2  # the same aspect at another size: resized, as before
    builder = robohop.MapBuilder()
    builder.add_frame(images[0])
    with pytest.raises(ValueError, match=r"^image: image is 320x120, which does not scale to the map's frame size "
                                         r"320x240 \(.*MapBuilder\(resize=True\) resizes it anyway\)$"):
        builder.add_frame(wide)
    assert builder.num_frames == 1
    resizing = robohop.MapBuilder(resize=True)
    resizing.add_frame(images[0])
    resizing.add_frame(wide)
    assert resizing.build().frame_size(1) == (320, 240)
