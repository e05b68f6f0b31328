import json, os, sys
T = sys.argv[1] if len(sys.argv) > 1 else 'ab'
D = '/tmp/h1art/ab'
print('| well, order | configured grid CPU p99 ms main → new | thesis grid CPU p50 ms main → new | thesis grid CPU p99 ms main → new (ratio) | thesis tail µs per evaluation main → new | hot µs with gradient main → new | thesis evaluations p99 main / new | thesis p99 / 0.5 ms |')
print('|---|---|---|---|---|---|---|---|')
for w in ('preset', 'strong'):
    for n in range(2, 9):
        r = {}
        for v in ('base', 'new'):
            f = f'{D}/{T}-{v}_{w}_r{n}.json'
            if not os.path.exists(f): break
            try: r[v] = json.load(open(f))['grids']
            except Exception: break
        if len(r) < 2: continue
        b, nn = r['base'], r['new']
        c = lambda g, k: g[k]
        tb, tn = b[1], nn[1]
        print(f"| {w} {n} | {1e3*b[0]['cpu_p99_s']:.3f} → {1e3*nn[0]['cpu_p99_s']:.3f} | {1e3*tb['cpu_p50_s']:.3f} → {1e3*tn['cpu_p50_s']:.3f} | {1e3*tb['cpu_p99_s']:.3f} → **{1e3*tn['cpu_p99_s']:.3f}** ({tn['cpu_p99_s']/tb['cpu_p99_s']:.2f}) | {1e6*tb['tail_cpu_per_evaluation_s']:.1f} → {1e6*tn['tail_cpu_per_evaluation_s']:.1f} | {1e6*tb['kernel_evaluation_s']:.1f} → {1e6*tn['kernel_evaluation_s']:.1f} | {tb['evaluations_p99']:.0f} / {tn['evaluations_p99']:.0f} | {tn['cpu_p99_s']/5e-4:.2f}× |")
