#!/usr/bin/env python3
"""Print the tables of docs/journal.md's orders 2-8 bench entries from their compact data.

Data (beside this script):
  orders-1221.csv       one row per `stickslip bench nmpc` run (12-20 and 12-21, issue 22)
  orders-1221-eval.csv  one row per scenario of the `stickslip eval` runs those sections cite

  python3 tools/bench/orders_table.py            # every table
  python3 tools/bench/orders_table.py budget w3  # some of them
  python3 tools/bench/orders_table.py --list     # their names

orders-1221.csv columns: set (the runs' old place under docs/eval/orders: "1220/bench" and
"1220/quiet" were docs/eval/orders/bench_* and quiet_*, "1221/X" was docs/eval/orders/1221/X_*),
model (preset = config/thesis-1200m.toml, strong = tests/control/data/thesis-1200m-strong-static.toml,
each with `[commission] order = N`), order, repeats, utc (the run's start from its log, else the
window the docs give), runtime_s (from the log: the next run's start minus this one's; an
estimate), load_start (1-min load average the log took before the run), load_run (the bench's own
"load average during the run"), code (the revision the run's README named; "main" where it named
none), added_in (the commit that added the raw files; they are all in git history at 3538cf1), cmd
(`stickslip bench nmpc CONFIG --artifact DIR` + this). Then per grid, c_ = the configured grid
("5 moves (controllers.toml)"), t_ = the thesis grid ("3 moves (uniform)"): wall p50/p99/max ms
(with 3 repeats p99 and max are the median and *_lo/*_hi the range over the repeats), thread-CPU
p50/p99/max ms, SLSQP evaluations p50/p99/max a solve, ev_budget (printed by the bench since
3ba0b52), deadline misses, ticks, flagged % (ticks with a solver flag), tail_us (thread CPU per
evaluation, median over the tail solves), hot_us (one hot evaluation with gradient), and per
scenario (cure, s7 = step 7-10, s10 = step 10-15) the settle time ("never", or one value per
repeat joined by ";" where the repeats differ) and evaluations p50/p99.
"""
import csv, os, statistics, sys

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = [(w, n) for w in ('preset', 'strong') for n in range(2, 9)]


def load(name):
    with open(os.path.join(HERE, name), newline='') as fh:
        return list(csv.DictReader(fh))


BENCH = {(r['set'], r['model'], int(r['order'])): r for r in load('orders-1221.csv')}
EVAL = load('orders-1221-eval.csv')


def v(s, w, n, col):
    x = BENCH[(s, w, n)][col]
    return float(x) if x not in ('',) else None


def f3(x): return f'{x:.3f}'
def f1(x): return f'{x:.1f}'
def f2(x): return f'{x:.2f}'
def fi(x): return f'{x:.0f}'


def rows(s):
    return [(w, n) for (w, n) in MODELS if (s, w, n) in BENCH]


def span(xs, fmt=f3):
    return f'{fmt(min(xs))}–{fmt(max(xs))}'


def header(title, cols):
    print(f'\n## {title}\n')
    print('| ' + ' | '.join(cols) + ' |')
    print('|' + '---|' * len(cols))


def line(cells):
    print('| ' + ' | '.join(cells) + ' |')


def window(s):
    us = [BENCH[(s, w, n)]['utc'] for w, n in rows(s)]
    ls = [float(BENCH[(s, w, n)]['load_run']) for w, n in rows(s) if BENCH[(s, w, n)]['load_run']]
    l0 = [float(BENCH[(s, w, n)]['load_start']) for w, n in rows(s) if BENCH[(s, w, n)]['load_start']]
    rt = [float(BENCH[(s, w, n)]['runtime_s']) for w, n in rows(s) if BENCH[(s, w, n)]['runtime_s']]
    out = f'{s}: {us[0]} … {us[-1]}'
    if l0: out += f', load at start {span(l0, f2)}'
    if ls: out += f', load during the runs {span(ls, f2)}'
    if rt: out += f', {sum(rt):.0f} s for {len(rt)} runs (from the log)'
    return out + f"; code {BENCH[(s, *rows(s)[0])]['code'] or '(not recorded)'}"


def t_loaded_1220():
    s = '1220/bench'
    header('Orders 2–8 after the fix, loaded run (12-20 18:38–18:41)',
           ['well, order', 'kernel', 'configured wall p50 / p99 / max ms', 'CPU p50 / p99 ms',
            'thesis wall p50 / p99 / max ms', 'CPU p50 / p99 ms', 'thesis evaluations p99, flagged %'])
    for w, n in rows(s):
        g = lambda c: v(s, w, n, c)
        line([f'{w} {n}', BENCH[(s, w, n)]['c_kernel'].split('x')[0] + 'x',
              f"{f3(g('c_p50_ms'))} / {f3(g('c_p99_ms'))} / {f3(g('c_max_ms'))}",
              f"{f3(g('c_cpu_p50_ms'))} / **{f3(g('c_cpu_p99_ms'))}**",
              f"{f3(g('t_p50_ms'))} / {f3(g('t_p99_ms'))} / {f3(g('t_max_ms'))}",
              f"{f3(g('t_cpu_p50_ms'))} / **{f3(g('t_cpu_p99_ms'))}**",
              f"{fi(g('t_ev_p99'))}, {f1(g('t_flagged_pct'))}"])
    R = rows(s)
    print(f"\n{window(s)}")
    print(f"configured CPU p99 {span([v(s, *m, 'c_cpu_p99_ms') for m in R])} ms, wall max "
          f"{span([v(s, *m, 'c_max_ms') for m in R], f1)}, CPU max ≤ {f3(max(v(s, *m, 'c_cpu_max_ms') for m in R))}; "
          f"thesis CPU p99 {span([v(s, *m, 't_cpu_p99_ms') for m in R])} ms "
          f"({span([v(s, *m, 't_cpu_p99_ms') / 0.5 for m in R], f2)}× 0.5 ms); "
          f"tail µs (both grids) {span([v(s, *m, c) for m in R for c in ('c_tail_us', 't_tail_us')], f1)}; "
          f"strong thesis flagged {span([v(s, 'strong', n, 't_flagged_pct') for n in range(2, 9)], f1)} %")


def t_quiet_1220():
    s = '1220/quiet'
    header('The same bench on a quiet machine (12-20 19:14–19:15); wall time',
           ['well, order', 'configured grid: p50 / p99 / max ms', 'thesis grid: p50 / p99 / max ms',
            'thesis evaluations p99', 'CPU p99 configured / thesis ms'])
    for w, n in rows(s):
        g = lambda c: v(s, w, n, c)
        line([f'{w} {n}', f"{f3(g('c_p50_ms'))} / **{f3(g('c_p99_ms'))}** / {f3(g('c_max_ms'))}",
              f"{f3(g('t_p50_ms'))} / **{f3(g('t_p99_ms'))}** / {f3(g('t_max_ms'))}", fi(g('t_ev_p99')),
              f"{f3(g('c_cpu_p99_ms'))} / {f3(g('t_cpu_p99_ms'))}"])
    R = rows(s)
    print(f"\n{window(s)}")
    print(f"configured p99 ≤ 0.5 ms: {sum(v(s, *m, 'c_p99_ms') <= 0.5 for m in R)} of {len(R)}; "
          f"thesis p99 ≤ 0.5 ms: {[f'{w} {n}' for w, n in R if v(s, w, n, 't_p99_ms') <= 0.5]}; "
          f"misses {sum(v(s, *m, 'c_misses') + v(s, *m, 't_misses') for m in R):.0f}; "
          f"tail µs {span([v(s, *m, c) for m in R for c in ('c_tail_us', 't_tail_us')], f1)}")


def t_main():
    s, c = '1221/main', '1221/costscale'
    header("Main today (11cb53d) and the objective scaled (costscale), 12-21 00:03–00:06",
           ['well, order', 'configured grid: CPU / wall p99 ms', 'thesis grid: CPU p50 / **p99** / wall p99 ms',
            'thesis evaluations p50 / p99, tail µs per evaluation', 'thesis p99 / 0.5 ms',
            'objective scaled: configured CPU p99 ratio (evaluations p99)', 'objective scaled: thesis CPU p50 / p99 ratio'])
    for w, n in rows(s):
        g = lambda col, st=s: v(st, w, n, col)
        line([f'{w} {n}', f"{f3(g('c_cpu_p99_ms'))} / {f3(g('c_p99_ms'))}",
              f"{f3(g('t_cpu_p50_ms'))} / **{f3(g('t_cpu_p99_ms'))}** / {f3(g('t_p99_ms'))}",
              f"{fi(g('t_ev_p50'))} / {fi(g('t_ev_p99'))}, {f1(g('t_tail_us'))}", f"{f2(g('t_cpu_p99_ms') / 0.5)}×",
              f"{f2(g('c_cpu_p99_ms', c) / g('c_cpu_p99_ms'))} ({fi(g('c_ev_p99'))}→{fi(g('c_ev_p99', c))})",
              f"{f2(g('t_cpu_p50_ms', c) / g('t_cpu_p50_ms'))} / {f2(g('t_cpu_p99_ms', c) / g('t_cpu_p99_ms'))}"])
    R = rows(s)
    print(f"\n{window(s)}\n{window(c)}")
    print(f"thesis met: {[f'{w} {n}' for w, n in R if v(s, w, n, 't_cpu_p99_ms') <= 0.5]}; "
          f"missed by {span([v(s, *m, 't_cpu_p99_ms') / 0.5 for m in R if v(s, *m, 't_cpu_p99_ms') > 0.5], f2)}×; "
          f"tail µs {span([v(s, *m, 't_tail_us') for m in R], f1)}; "
          f"thesis cure settles: {sum(BENCH[(s, *m)]['t_cure_settle_s'] != 'never' for m in R)} of {len(R)}, "
          f"configured cure settles: {sum(BENCH[(s, *m)]['c_cure_settle_s'] != 'never' for m in R)} of {len(R)}")
    print(f"costscale: thesis ev p50 {span([v(c, *m, 't_ev_p50') for m in R], fi)} (main {span([v(s, *m, 't_ev_p50') for m in R], fi)}), "
          f"thesis CPU p50 ratio {span([v(c, *m, 't_cpu_p50_ms') / v(s, *m, 't_cpu_p50_ms') for m in R], f2)}, "
          f"thesis CPU p99 ratio > 1 on {sum(v(c, *m, 't_cpu_p99_ms') > v(s, *m, 't_cpu_p99_ms') for m in R)} of {len(R)}")


def pair_table(title, a, b, wall=False, ev=True):
    cols = ['well, order', 'configured grid', 'thesis grid (ratio)']
    if wall: cols.append('thesis wall p99 ms')
    cols.append('thesis tail µs per evaluation')
    if ev: cols.append('thesis evaluations p99 main / new')
    cols.append('thesis p99 / 0.5 ms')
    header(title, cols)
    ratios = []
    for w, n in rows(a):
        g = lambda col, st: v(st, w, n, col)
        r = g('t_cpu_p99_ms', b) / g('t_cpu_p99_ms', a); ratios.append(r)
        cells = [f'{w} {n}', f"{f3(g('c_cpu_p99_ms', a))} → {f3(g('c_cpu_p99_ms', b))}",
                 f"{f3(g('t_cpu_p99_ms', a))} → **{f3(g('t_cpu_p99_ms', b))}** ({f2(r)})"]
        if wall: cells.append(f2(g('t_p99_ms', b)))
        cells.append(f"{f1(g('t_tail_us', a))} → {f1(g('t_tail_us', b))}")
        if ev: cells.append(f"{fi(g('t_ev_p99', a))} / {fi(g('t_ev_p99', b))}")
        cells.append(f"{f2(g('t_cpu_p99_ms', b) / 0.5)}×")
        line(cells)
    R = rows(a)
    print(f"\n{window(a)}\n{window(b)}")
    print(f"thesis ratio {span(ratios, f2)} (median {f2(statistics.median(ratios))}, > 1 on {sum(r > 1 for r in ratios)}); "
          f"new thesis met: {[f'{w} {n}' for w, n in R if v(b, w, n, 't_cpu_p99_ms') <= 0.5]}; "
          f"missed by {span([v(b, *m, 't_cpu_p99_ms') / 0.5 for m in R if v(b, *m, 't_cpu_p99_ms') > 0.5], f2)}×; "
          f"new configured CPU p99 {span([v(b, *m, 'c_cpu_p99_ms') for m in R])}")


def t_lazy():
    pair_table('No adjoint at a rejected first trial: main → change, 12-21 00:36–00:39 (thread CPU p99 ms)',
               '1221/lazy-main', '1221/lazy')


def t_q_lazy():
    pair_table('The same pair in a quieter window, 12-21 00:43–00:45', '1221/q-main', '1221/q-lazy', wall=True, ev=False)


def kernel_table(tag):
    a, b = f'1221/kernel/{tag}-base', f'1221/kernel/{tag}-new'
    header(f'A cheaper evaluation, same bits: main (af32985) → change, {tag}-*',
           ['well, order', 'configured grid CPU p99 ms main → new', 'thesis grid CPU p50 ms main → new',
            'thesis grid CPU p99 ms main → new (ratio)', 'thesis tail µs per evaluation main → new',
            'hot µs with gradient main → new', 'thesis evaluations p99 main / new', 'thesis p99 / 0.5 ms'])
    ratios, tails = [], []
    for w, n in rows(a):
        g = lambda col, st: v(st, w, n, col)
        r = g('t_cpu_p99_ms', b) / g('t_cpu_p99_ms', a); ratios.append(r)
        tails.append(g('t_tail_us', b) / g('t_tail_us', a))
        line([f'{w} {n}', f"{f3(g('c_cpu_p99_ms', a))} → {f3(g('c_cpu_p99_ms', b))}",
              f"{f3(g('t_cpu_p50_ms', a))} → {f3(g('t_cpu_p50_ms', b))}",
              f"{f3(g('t_cpu_p99_ms', a))} → **{f3(g('t_cpu_p99_ms', b))}** ({f2(r)})",
              f"{f1(g('t_tail_us', a))} → {f1(g('t_tail_us', b))}", f"{f1(g('t_hot_us', a))} → {f1(g('t_hot_us', b))}",
              f"{fi(g('t_ev_p99', a))} / {fi(g('t_ev_p99', b))}", f"{f2(g('t_cpu_p99_ms', b) / 0.5)}×"])
    R = rows(a)
    print(f"\n{window(a)}\n{window(b)}")
    print(f"thesis CPU p99 ratio {span(ratios, f2)} (median {f2(statistics.median(ratios))}); tail ratio median "
          f"{f2(statistics.median(tails))}; new thesis met: {[f'{w} {n}' for w, n in R if v(b, w, n, 't_cpu_p99_ms') <= 0.5]}, "
          f"missed by {span([v(b, *m, 't_cpu_p99_ms') / 0.5 for m in R if v(b, *m, 't_cpu_p99_ms') > 0.5], f2)}×; "
          f"configured CPU p99 (both) {span([v(x, *m, 'c_cpu_p99_ms') for m in R for x in (a, b)])}; "
          f"new thesis tail µs {span([v(b, *m, 't_tail_us') for m in R], f1)}; "
          f"new thesis flagged % preset {span([v(b, 'preset', n, 't_flagged_pct') for n in range(2, 9)], f1)}, "
          f"strong {span([v(b, 'strong', n, 't_flagged_pct') for n in range(2, 9)], f1)}")


def t_kernel_ab2(): kernel_table('ab2')
def t_kernel_ab(): kernel_table('ab')


def budget_table(s, title):
    header(title, ['well, order', 'configured grid CPU p99 ms (evaluations p99)', 'thesis grid CPU p99 ms',
                   'thesis wall p99 ms (range)', 'thesis max ms (range)', 'thesis evaluations p99',
                   'thesis p99 / 0.5 ms', 'thesis CPU p50 / CPU max ms'])
    for w, n in rows(s):
        g = lambda col: v(s, w, n, col)
        line([f'{w} {n}', f"{f3(g('c_cpu_p99_ms'))} ({fi(g('c_ev_p99'))})", f"**{f3(g('t_cpu_p99_ms'))}**",
              f"{f3(g('t_p99_ms'))} ({f3(g('t_p99_lo_ms'))}–{f3(g('t_p99_hi_ms'))})",
              f"{f3(g('t_max_ms'))} ({f3(g('t_max_lo_ms'))}–{f3(g('t_max_hi_ms'))})", fi(g('t_ev_p99')),
              f"{f2(g('t_cpu_p99_ms') / 0.5)}×", f"{f3(g('t_cpu_p50_ms'))} / {f3(g('t_cpu_max_ms'))}"])
    R = rows(s)
    # with 3 repeats, median and range are all three values
    maxes = [x for m in R for x in (v(s, *m, 't_max_lo_ms'), v(s, *m, 't_max_ms'), v(s, *m, 't_max_hi_ms'))]
    print(f"\n{window(s)}")
    print(f"thesis CPU p99 {span([v(s, *m, 't_cpu_p99_ms') for m in R])} "
          f"({span([v(s, *m, 't_cpu_p99_ms') / 0.5 for m in R], f2)}×), within 0.5 ms: "
          f"{sum(v(s, *m, 't_cpu_p99_ms') <= 0.5 for m in R)} of {len(R)}; wall p99 every repeat "
          f"{span([x for m in R for x in (v(s, *m, 't_p99_lo_ms'), v(s, *m, 't_p99_hi_ms'))])}; "
          f"thesis max ≤ 2 ms in {sum(x <= 2 for x in maxes)} of {len(maxes)} repeats; thesis CPU max ≤ "
          f"{f3(max(v(s, *m, 't_cpu_max_ms') for m in R))}; configured CPU p99 {span([v(s, *m, 'c_cpu_p99_ms') for m in R])}, "
          f"configured CPU max ≤ {f3(max(v(s, *m, 'c_cpu_max_ms') for m in R))} (configured ev max {span([v(s, *m, 'c_ev_max') for m in R], fi)}); "
          f"misses {sum(v(s, *m, 'c_misses') + v(s, *m, 't_misses') for m in R):.0f}; "
          f"thesis flagged % preset {span([v(s, 'preset', n, 't_flagged_pct') for n in range(2, 9)], f1)}, "
          f"strong {span([v(s, 'strong', n, 't_flagged_pct') for n in range(2, 9)], f1)}")
    if s != '1221/budget':
        r = [v(s, *m, 't_cpu_p50_ms') / v('1221/budget', *m, 't_cpu_p50_ms') for m in R]
        print(f"thesis CPU p50 against the first window (1221/budget): {span(r, f2)}×, median {f2(statistics.median(r))}×")


def t_budget():
    budget_table('1221/budget', 'Bench with the work budget (max_steps 1920), 12-21 06:24–06:27, p99: median of 3 repeats (range)')


def t_w2():
    budget_table('1221/budget/w2', 'The work budget, second window (12-21 06:53–06:56)')


def t_w3():
    budget_table('1221/budget/w3', 'The work budget, third window on the final code (12-21 07:48–07:51)')


def t_lazy_order8():
    a, b = '1221/budget/lazy-order8/before', '1221/budget/lazy-order8/after'
    header("Order 8's lazyProduct trial (not adopted), 12-21 07:01–07:04: before → after",
           ['well, order', 'thesis CPU p50 ms', 'thesis CPU p99 ms (ratio)', 'configured cure settle s',
            'settle s configured steps / thesis step 10-15', 'thesis evaluations p50 / p99'])
    for w, n in rows(a):
        g = lambda col, st: v(st, w, n, col)
        S = lambda col, st: BENCH[(st, w, n)][col]
        line([f'{w} {n}', f"{f3(g('t_cpu_p50_ms', a))} → {f3(g('t_cpu_p50_ms', b))} ({f2(g('t_cpu_p50_ms', b) / g('t_cpu_p50_ms', a))})",
              f"{f3(g('t_cpu_p99_ms', a))} → {f3(g('t_cpu_p99_ms', b))} ({f2(g('t_cpu_p99_ms', b) / g('t_cpu_p99_ms', a))})",
              f"{S('c_cure_settle_s', a)} → {S('c_cure_settle_s', b)}",
              f"{S('c_s7_settle_s', a)}, {S('c_s10_settle_s', a)}, {S('t_s10_settle_s', a)} → "
              f"{S('c_s7_settle_s', b)}, {S('c_s10_settle_s', b)}, {S('t_s10_settle_s', b)}",
              f"{fi(g('t_ev_p50', a))} / {fi(g('t_ev_p99', a))} → {fi(g('t_ev_p50', b))} / {fi(g('t_ev_p99', b))}"])
    R = rows(a)
    print(f"\n{window(a)}; thesis CPU p99 (both) {span([v(x, *m, 't_cpu_p99_ms') for m in R for x in (a, b)])}")


def t_configured_ab():
    a, b = '1221/budget/configured-ab/base', '1221/budget/configured-ab/lead'
    header('max_steps on the configured grid: main (0b1c13e, base) against the change (lead), --moves 0',
           ['well, order', 'settle s cure / 7-10 / 10-15 (base; lead where it differs)', 'evaluations p50/p99 per scenario (base; lead where it differs)', 'CPU p99 ms base → lead'])
    same = total = 0
    for w, n in rows(a):
        S = lambda col, st: BENCH[(st, w, n)][col]
        cells_s, cells_e = [], []
        for sc in ('cure', 's7', 's10'):
            total += 1
            ka = (S(f'c_{sc}_settle_s', a), S(f'c_{sc}_ev_p50', a), S(f'c_{sc}_ev_p99', a))
            kb = (S(f'c_{sc}_settle_s', b), S(f'c_{sc}_ev_p50', b), S(f'c_{sc}_ev_p99', b))
            same += ka == kb
            cells_s.append(ka[0] if ka[0] == kb[0] else f'{ka[0]} ≠ {kb[0]}')
            cells_e.append(f'{ka[1]}/{ka[2]}' if ka[1:] == kb[1:] else f'{ka[1]}/{ka[2]} ≠ {kb[1]}/{kb[2]}')
        line([f'{w} {n}', ' / '.join(cells_s), ' , '.join(cells_e),
              f"{f3(v(a, w, n, 'c_cpu_p99_ms'))} → {f3(v(b, w, n, 'c_cpu_p99_ms'))}"])
    print(f'\n{window(a)}\nscenarios with the same settle time and evaluations p50 / p99: {same} of {total}')


def t_chain():
    a, b = '1221/chain-main', '1221/chain'
    header('A shorter serial chain (chain.patch, not adopted), 12-21 00:27–00:28: main → chain',
           ['well, order', 'thesis tail µs', 'thesis CPU p99 ms', 'configured CPU p99 ms'])
    for w, n in rows(a):
        g = lambda col, st: v(st, w, n, col)
        line([f'{w} {n}', f"{f1(g('t_tail_us', a))} → {f1(g('t_tail_us', b))}",
              f"{f3(g('t_cpu_p99_ms', a))} → {f3(g('t_cpu_p99_ms', b))}",
              f"{f3(g('c_cpu_p99_ms', a))} → {f3(g('c_cpu_p99_ms', b))}"])
    print(f'\n{window(a)}')


def t_flagged():
    a, b = '1221/kernel/ab2-new', '1221/budget'
    header('Flagged share of thesis-grid ticks at 40 evaluations (kernel/ab2-new) and at 21 (budget)',
           ['well, order', 'flagged % at 40', 'flagged % at 21', 'thesis evaluations p99 at 40 / 21'])
    for w, n in rows(b):
        line([f'{w} {n}', f1(v(a, w, n, 't_flagged_pct')), f1(v(b, w, n, 't_flagged_pct')),
              f"{fi(v(a, w, n, 't_ev_p99'))} / {fi(v(b, w, n, 't_ev_p99'))}"])


ECOLS = ['settle_s', 'sse_pct', 'ssi', 'over_pct', 'viol', 'flag_pct', 'est_rms', 'p99_ms']


def eval_set(s):
    return [r for r in EVAL if r['set'] == s]


def phases(rs):
    ph = [r['settle_s'] for r in rs if r['scenario'].startswith('cure on at')]
    ok = [float(x) for x in ph if x != 'never']
    return (f'{statistics.mean(ok):.2f} ({min(ok):.2f}–{max(ok):.2f}), never {len(ph) - len(ok)}' if ok
            else f'never {len(ph)} of {len(ph)}') if ph else '–'


def t_evals():
    groups = [('max_time 1 s (no time budget), preset commissioned 12-20 23:53',
               ['1221/eval_main', '1221/eval_lazy', '1221/eval_costscale', '1221/eval_chain']),
              ('the default controllers.toml (4 ms budget)', ['1221/eval_main_budget', '1221/eval_lazy_budget']),
              ('the thesis grid, max_time 1 s (4 states, commissioned 12-21 02:4x)',
               ['1221/budget/thesis-grid-eval_max40', '1221/budget/thesis-grid-eval_steps1920']),
              ('--solve-time 0.1, preset 4 states', ['1221/kernel/eval_base_preset_r4', '1221/kernel/eval_new_preset_r4']),
              ('--solve-time 0.1, strong 7 states', ['1221/kernel/eval_base_strong_r7', '1221/kernel/eval_new_strong_r7'])]
    for title, sets in groups:
        header(f'stickslip eval, {title}: settle s (other columns where they differ from the first set, p99_ms aside)',
               ['scenario'] + [s.split('/')[-1] for s in sets])
        ref = eval_set(sets[0])
        data = [eval_set(s) for s in sets]
        for i, r0 in enumerate(ref):
            cells = [r0['scenario']]
            for d in data:
                r = d[i]; assert r['scenario'] == r0['scenario']
                diff = [f"{c} {r0[c]}→{r[c]}" for c in ECOLS[1:-1] if r[c] != r0[c]]
                cells.append(r['settle_s'] + (f" ({'; '.join(diff)})" if diff else ''))
            line(cells)
        line(['10 switch-on phases: mean (min–max)'] + [phases(d) for d in data])
        for s, d in zip(sets[1:], data[1:]):
            nd = sum(any(r[c] != r0[c] for c in ECOLS[:-1]) for r, r0 in zip(d, ref))
            print(f'\n{s} against {sets[0]}: {nd} of {len(ref)} scenarios differ in a column other than p99_ms')
        if 'thesis-grid' in sets[0]:
            for s, d in zip(sets, data):
                ssi = [float(r['ssi']) for r in d if not r['scenario'].startswith('step')]
                print(f"{s}: SSI of the 17 runs but the steps {min(ssi):.2f}–{max(ssi):.2f} (mean {statistics.mean(ssi):.2f}); "
                      f"settled {sum(r['settle_s'] != 'never' for r in d)} of {len(d)}; "
                      f"cure sse {d[0]['sse_pct']} %, switch-on at 10.18 s sse {d[4]['sse_pct']} %")


TABLES = {'loaded-1220': t_loaded_1220, 'quiet-1220': t_quiet_1220, 'main': t_main, 'lazy': t_lazy,
          'q-lazy': t_q_lazy, 'kernel-ab2': t_kernel_ab2, 'kernel-ab': t_kernel_ab, 'budget': t_budget,
          'configured-ab': t_configured_ab, 'flagged': t_flagged, 'w2': t_w2, 'w3': t_w3,
          'lazy-order8': t_lazy_order8, 'chain': t_chain, 'evals': t_evals}

if __name__ == '__main__':
    args = sys.argv[1:]
    if '--list' in args:
        print('\n'.join(TABLES)); sys.exit(0)
    for a in args:
        if a not in TABLES: sys.exit(f'unknown table {a!r}; --list names them')
    for name in args or TABLES:
        TABLES[name]()
