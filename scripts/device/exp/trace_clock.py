# trace_clock.py: the trace kernel's timeline from the files `KDTREE_SHADER_CLOCK=1
# KDTREE_PROFILE_DUMP=DIR kdtree-vk bench SCENE --config balanced ...` writes (branch
# exp/trace-spec; the config must trace with leaf boxes: `balanced` on GPUs, `balanced,leaf-boxes`
# on lavapipe). KIND_clock.bin holds, per invocation of the shipped boxes kernel, the device clock
# at its start and end (low words) and the SM cycles between (trace.glsl's KD_CLOCK);
# KIND_counts.bin the counting kernel's per-ray counts for the same rays in the same order.
# Per kind it prints, over warps of W consecutive invocations (default 32, NVIDIA's subgroup):
# the in-shader span, when the warps start and end (one wave, or waves?), how many are in flight
# through the span, and for the warps with work their SM cycles per loop iteration (interior
# steps + triangle tests of the warp's longest ray): the longest warps' against the median's.
# Pure Python (the device machine may have no numpy): python3 trace_clock.py DIR [W]
import array
import sys

d = sys.argv[1]
W = int(sys.argv[2]) if len(sys.argv) > 2 else 32


def load(path):
    a = array.array('I')
    with open(path, 'rb') as f:
        a.frombytes(f.read())
    return a


def pct(v, ps):
    s = sorted(v)
    return [s[min(len(s) - 1, int(p / 100 * len(s)))] for p in ps] if s else [0] * len(ps)


for kind in ['Primary', 'Shadow', 'Diffuse']:
    try:
        c = load(f'{d}/{kind}_clock.bin')
        n = load(f'{d}/{kind}_counts.bin')
    except OSError as e:
        print(kind, 'no dump:', e)
        continue
    rays = len(c) // 4
    # device clock (ns on NVIDIA): low words, unwrapped against the first start
    base = c[0]
    unwrap = lambda v: [(x - base + 2**31) % 2**32 - 2**31 for x in v]
    st, en, cy = unwrap(c[0::4]), unwrap(c[1::4]), c[2::4]
    work = [a + b for a, b in zip(n[0::4], n[2::4])]
    t0 = min(st)
    warps = [(min(st[w:w + W]) - t0, max(en[w:w + W]) - t0, max(cy[w:w + W]), max(work[w:w + W]),
              sum(work[w:w + W])) for w in range(0, rays - W + 1, W)]
    span = max(x[1] for x in warps)
    busy = [x for x in warps if x[3] > 0]
    print(f'{kind}: {rays} invocations, {len(warps)} warps of {W}, {len(busy)} with work; span {span / 1000:.1f} us')
    q = [10, 50, 90, 99, 100]
    print('  warp start us  p10/50/90/99/max', [round(x / 1000, 1) for x in pct([x[0] for x in warps], q)])
    print('  warp end us    p10/50/90/99/max', [round(x / 1000, 1) for x in pct([x[1] for x in warps], q)])
    dur = [x[1] - x[0] for x in warps]
    print('  warp length us p10/50/90/99/max', [round(x / 1000, 2) for x in pct(dur, q)])
    if busy:
        bd = sorted(busy, key=lambda x: x[1] - x[0])
        top = bd[-max(1, len(bd) // 100):]
        cpi = lambda xs: sorted(x[2] / x[3] for x in xs)[len(xs) // 2]
        lw = bd[-1]
        print(f'  warps with work: median {cpi(bd):.0f} SM cycles an iteration, the longest 1% {cpi(top):.0f};'
              f' the longest warp {(lw[1] - lw[0]) / 1000:.1f} us, {lw[3]} iterations, {lw[2]} cycles'
              f' ({lw[2] / lw[3]:.0f} a iteration), from {lw[0] / 1000:.1f} to {lw[1] / 1000:.1f} us')
    # warps in flight at tenths of the span
    line = []
    for k in range(1, 10):
        t = span * k / 10
        line.append(sum(1 for x in warps if x[0] <= t < x[1]))
    print('  in flight at 0.1..0.9 of the span', line)
    # which model a warp's cycles follow: lanes in lockstep (cycles ~ its longest ray's iterations)
    # or lanes one after another (cycles ~ the sum of its rays' iterations): warps by the ratio
    # s = sum / longest (1: one ray with work, 32: all alike), cycles per longest-ray iteration
    # and per summed iteration
    if busy:
        print('  sum/longest bucket: warps, median cycles per longest-ray iteration, per summed iteration')
        for lo, hi in [(1, 1.5), (1.5, 3), (3, 6), (6, 12), (12, 33)]:
            b = [x for x in busy if lo <= x[4] / x[3] < hi]
            if b:
                a = sorted(x[2] / x[3] for x in b)[len(b) // 2]
                c = sorted(x[2] / x[4] for x in b)[len(b) // 2]
                print(f'    [{lo}, {hi}): {len(b)} warps, {a:.0f}, {c:.0f}')
