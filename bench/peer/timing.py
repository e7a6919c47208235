"""The timing policy shared by the Python sides of the peer comparison
(peer_ops.py: networkx/scipy/numpy; robohop_py_ops.py: the robohop module)."""
import statistics
import time


def measure(fn, min_seconds, min_runs=3, max_runs=15, long_run=60.0):
    return measure_both(fn, min_seconds, min_runs, max_runs, long_run)[:5]


def measure_both(fn, min_seconds, min_runs=3, max_runs=15, long_run=60.0):
    """Runs fn until it has run min_runs times (3 when the first run took
    under 1 s, 2 under long_run seconds, else 1) and min_seconds in total, at
    most max_runs times; returns (fastest seconds, runs, last result, median
    seconds, first seconds) - the policy of robohop bench (see its
    bench_measure.h: on VMs the first touch of fresh memory is slow, so slow
    operations are timed twice). measure_both returns the least thread CPU
    time of a run too, sixth (robohop bench's cpu_seconds: preemption on a
    shared machine left out)."""
    times, cpu, result, want = [], [], None, min_runs
    while True:
        result = None  # free the previous result before the next run
        c0 = time.thread_time()
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
        if len(times) == 1:
            want = min(want, 3 if times[0] < 1.0 else 2 if times[0] < long_run else 1)
        if (sum(times) >= min_seconds and len(times) >= want) or len(times) >= max_runs:
            break
    return min(times), len(times), result, statistics.median(times), times[0], min(cpu)
