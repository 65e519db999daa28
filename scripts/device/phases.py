# phases.py: one line a scene of each `$R/stB.<i>.json` that common.sh's alt_bench wrote, in run
# order: the build (and against the driver's FAST_TRACE where the bench ran it), the
# phase-timestamped build's split and subtree pass (its counting pass, and its write pass with the
# header), the traces, the mismatches; any third config's build beside. Argument: $R.
import glob, json, sys
R = sys.argv[1]
for f in sorted(glob.glob(R + '/st*.json'), key=lambda f: int(f.split('.')[-2])):
    b = f.split('/')[-1][2:].split('.')[0]
    by = {}
    for x in json.load(open(f)):
        d = by.setdefault(x['scene'].replace('.obj.gz', '')[:16], {})
        # (a configuration run twice: the later series is the row, the first one beside it)
        if x['config'] in d:
            d[x['config'] + ' (first)'] = d[x['config']]
        d[x['config']] = x
    for sc, c in by.items():
        a, p, d = c.get('balanced'), c.get('balanced,phase-ts'), c.get('vk_as_fast_trace')
        if not a or not p:
            continue
        more = ['%s %.3f%s' % (k, x['build_ms_median'], (' split %.3f sub %.3f' % (x['split_ms'], x['subtree_ms']))
                               if 'phase-ts' in k else '') for k, x in c.items()
                if k not in ('balanced', 'balanced,phase-ts') and not k.startswith('vk_')]
        print('%s %-16s build %6.3f%s | ts %6.3f split %5.3f sub %5.3f count %5.3f place %5.3f write %5.3f '
              '| prim %.3f shad %.3f diff %.3f | mm %d/%d/%d | tree %.1f MiB%s' % (
                  b, sc, a['build_ms_median'], (' (%.2fx)' % (a['build_ms_median'] / d['build_ms_median'])) if d else '',
                  p['build_ms_median'], p['split_ms'], p['subtree_ms'], p['subtree_count_ms'], p['subtree_place_ms'],
                  p['subtree_ms'] - p['subtree_count_ms'] - p['subtree_place_ms'], a['trace_primary_ms'],
                  a['trace_shadow_ms'], a['trace_diffuse_ms'], a['mismatches'], a['shadow_mismatches'],
                  a['diffuse_mismatches'], (a.get('tree_bytes') or 0) / 2**20, ''.join(' | ' + m for m in more)))
