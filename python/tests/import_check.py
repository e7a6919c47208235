"""CTest `python_import_loads_no_libtorch`: `import robohop` maps no libtorch
(nor libc10 or robohop's torch plugin) into the process and imports no numpy;
both load only when used. Exits 1 naming what was loaded."""
import sys

import robohop  # noqa: F401

with open("/proc/self/maps") as f:
    maps = f.read()
loaded = sorted({line.split()[-1] for line in maps.splitlines()
                 if any(k in line for k in ("libtorch", "libc10", "librobohop_torch"))})
problems = [f"mapped after import: {p}" for p in loaded]
if "numpy" in sys.modules:
    problems.append("numpy was imported")
if "robohop._robohop" not in sys.modules:
    problems.append("robohop._robohop was not imported (wrong PYTHONPATH?)")
for p in problems:
    print("import robohop: " + p, file=sys.stderr)
print("import robohop: no libtorch, no numpy" if not problems else "", end="")
sys.exit(1 if problems else 0)
