"""Measure the deepest serial URDF chain that Pinocchio's URDF parser builds without crashing.

Each depth is tried in a fresh subprocess (a crash is a signal, not an exception), in the main thread
and in a thread with a 2 MiB stack (glibc's default thread stack when `ulimit -s` is unlimited; Dask
runs tasks in threads). Bisection between --low and --high. The limit `description.MAX_TREE_DEPTH`
keeps a margin below the smallest depth measured here.

    .venv/bin/python tools/urdf_depth_limit.py [--low 100] [--high 20000]
"""
import argparse
import subprocess
import sys

CHILD = r'''
import sys, threading
import pinocchio as pin
n, stack = int(sys.argv[1]), int(sys.argv[2])
links = "".join(f'<link name="l{i}"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>' for i in range(n + 1))
joints = "".join(f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
                 f'<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>' for i in range(n))
text = f'<robot name="chain">{links}{joints}</robot>'
def build():
    pin.buildModelFromXML(text)
    pin.buildGeomFromUrdfString(pin.buildModelFromXML(text), text, pin.GeometryType.VISUAL)
if stack:
    threading.stack_size(stack)
    t = threading.Thread(target=build)
    t.start()
    t.join()
else:
    build()
'''


def survives(n: int, stack: int) -> bool:
    r = subprocess.run([sys.executable, "-c", CHILD, str(n), str(stack)], capture_output=True)
    return r.returncode == 0


def limit(low: int, high: int, stack: int) -> int:
    """The largest depth in [low, high) that builds (bisection; assumes low builds)."""
    if survives(high, stack):
        return high
    while high - low > max(1, low // 100):
        mid = (low + high) // 2
        low, high = (mid, high) if survives(mid, stack) else (low, mid)
    return low


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--low", type=int, default=100)
    ap.add_argument("--high", type=int, default=20000)
    a = ap.parse_args()
    for stack, what in ((0, "main thread"), (2 * 1024 * 1024, "thread with a 2 MiB stack")):
        print(f"{what}: builds up to ~{limit(a.low, a.high, stack)} links deep")


if __name__ == "__main__":
    main()
