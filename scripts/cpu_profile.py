"""Chrome's sampling profile (CDP `Profiler.stop`) tallied by function, for the profiling
scripts (scripts/profile_drag.py, scripts/profile_first.py)."""

import collections


def tally(prof):
    """(own, inclusive, total): each function's time of its own and with its callees, in
    µs (a function counted once per sample however often it is on the stack), and the
    profile's whole time."""
    nodes = {n["id"]: n for n in prof["nodes"]}
    parent = {c: n["id"] for n in prof["nodes"] for c in n.get("children", [])}
    own, incl = collections.Counter(), collections.Counter()
    total = 0
    for sid, dt in zip(prof["samples"], prof["timeDeltas"]):
        total += dt
        cf = nodes[sid]["callFrame"]
        own[cf["functionName"] or cf["url"][-30:] or "(anonymous)"] += dt
        seen, x = set(), sid
        while x is not None:
            name = nodes[x]["callFrame"]["functionName"]
            if name not in seen:
                incl[name] += dt
                seen.add(name)
            x = parent.get(x)
    return own, incl, total
