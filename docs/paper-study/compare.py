"""The comparison with the paper (docs/guide/ensembles-and-clusters.md, "The paper's study,
reproduced"), from an ensemble's results.csv and the line-height sweep's sweep.csv:

    python3 docs/paper-study/compare.py docs/paper-study/results.csv docs/paper-study/sweep.csv

critical-load statistics, the correlations with Fisher-z 95 % intervals, where the floes lie
against the sweep's curve (linear between its points) at their most vertical segment's H,
and how the critical load changes with only that segment kept."""
import csv, math, sys
res = list(csv.DictReader(open(sys.argv[1])))
sw = list(csv.DictReader(open(sys.argv[2])))
H = [float(r['height']) for r in sw]
C = [float(r['critical_load']) if r['critical_load'] else float('nan') for r in sw]
def curve(h):
    if h <= H[0]: return C[0]
    for i in range(1, len(H)):
        if h <= H[i]:
            t = (h - H[i-1]) / (H[i] - H[i-1]); return C[i-1] + t * (C[i] - C[i-1])
    return C[-1]
n = len(res)
cl = [float(r['critical_load']) for r in res if r['critical_load']]
print('n', n, 'broken', len(cl), 'min/median/mean/max', min(cl), sorted(cl)[len(cl)//2], sum(cl)/len(cl), max(cl))
def corr(x, y):
    mx, my = sum(x)/len(x), sum(y)/len(y)
    sxy = sum((a-mx)*(b-my) for a, b in zip(x, y)); sxx = sum((a-mx)**2 for a in x); syy = sum((b-my)**2 for b in y)
    r = sxy / math.sqrt(sxx*syy); z = math.atanh(r); se = 1/math.sqrt(len(x)-3)
    return r, math.tanh(z-1.96*se), math.tanh(z+1.96*se)
rows = [r for r in res if r['critical_load']]
y = [float(r['critical_load']) for r in rows]
for k in ['mean_thickness', 'alpha', 'most_vertical_height']:
    print(k, 'r=%.3f (95%%: %.3f to %.3f)' % corr([float(r[k]) for r in rows], y))
above = []; at_or_below = 0
for r in rows:
    h = float(r['most_vertical_height']); c = float(r['critical_load']); cu = curve(h)
    if c <= cu + 1e-6: at_or_below += 1
    else: above.append((h, c, cu))
print('curve at or above', at_or_below, 'of', len(rows), '; above:', len(above), 'H<0.25:', sum(1 for a in above if a[0] < 0.25), 'within one step:', sum(1 for a in above if a[1]-a[2] <= 5000+1e-6))
mv = [(float(r['critical_load']), float(r['critical_load_most_vertical'])) for r in rows if r.get('critical_load_most_vertical')]
d = [b-a for a, b in mv]
print('most vertical alone: n', len(mv), 'rise', sum(1 for x in d if x > 0), 'equal', sum(1 for x in d if x == 0), 'fall', sum(1 for x in d if x < 0), 'mean %.0f max %.0f' % (sum(d)/len(d), max(d)))
it = [int(r['iterations']) for r in res]; sec = [float(r['seconds']) for r in res]
print('iterations mean %.1f; seconds per floe (with rerun) mean %.2f, total %.0f' % (sum(it)/len(it), sum(sec)/len(sec), sum(sec)))
