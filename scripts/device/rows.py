# rows.py: one line a row of `bench --json` files, for the device scripts' summaries (copied into
# .carry with them). Arguments: TAG=FILE ... ; a two-level row (instances) gets its own line.
import json, sys
for arg in sys.argv[1:]:
    tag, f = arg.split('=', 1)
    try:
        rows = json.load(open(f))
    except Exception as e:
        print(tag, f, 'missing', e)
        continue
    for x in rows:
        if x.get('instances'):
            print('%-6s %-16s inst %d tris %d/%d | mesh %8.2f top %7.3f (%.3f-%.3f) | prim %6.3f %6.0f Mr/s shad %6.3f %6.0f Mr/s | mm %d/%d of %d agree %s | MiB %.1f/%.1f' % (
                tag, x['config'], x['instances'], x['triangles'], x['instanced_triangles'], x['mesh_build_ms'],
                x['build_ms_median'], x['build_ms_min'], x['build_ms_max'], x['trace_primary_ms'], x['primary_mrays_s'],
                x['trace_shadow_ms'], x['shadow_mrays_s'], x['mismatches'], x['shadow_mismatches'], x['rays_checked'],
                x.get('agreement_mismatches'), (x.get('tree_bytes') or 0) / 2**20, x['gpu_memory_bytes'] / 2**20))
        else:
            cr = x.get('clock_ratio')
            print('%-6s %-16s %-26s build %7.3f (%.3f-%.3f) clk %s split %6.3f sub %6.3f | prim %6.3f shad %6.3f diff %6.3f | mm %d/%d/%d | MiB %.1f/%.1f' % (
                tag, x['scene'].replace('.obj.gz', '')[:16], x['config'][:26], x['build_ms_median'], x['build_ms_min'], x['build_ms_max'],
                '%.3f' % cr if isinstance(cr, float) else '-',
                x.get('split_ms') or 0, x.get('subtree_ms') or 0, x['trace_primary_ms'], x['trace_shadow_ms'], x.get('trace_diffuse_ms') or 0,
                x['mismatches'], x.get('shadow_mismatches') or 0, x.get('diffuse_mismatches') or 0,
                (x.get('tree_bytes') or 0) / 2**20, (x.get('gpu_memory_bytes') or 0) / 2**20))
