"""Compare two bench/plan_all.py JSONL files: outcomes, action sequences, durations, planning time.

    python compare.py BEFORE.jsonl AFTER.jsonl
"""
import json, statistics, sys
def load(p):
    return {(r['domain'], r['scene'], r['goal']): r for r in map(json.loads, open(p)) if r}
a, b = load(sys.argv[1]), load(sys.argv[2])
common = sorted(set(a) & set(b))
same_steps = sum(a[k].get('steps') == b[k].get('steps') for k in common)
same_ok = sum(a[k]['solved'] == b[k]['solved'] for k in common)
print(f"pairs in both: {len(common)}; same solved/failed: {same_ok}; same action sequences: {same_steps}")
print("solved before", sum(a[k]['solved'] for k in common), "after", sum(b[k]['solved'] for k in common))
for k in common:
    if a[k].get('steps') != b[k].get('steps') or a[k]['solved'] != b[k]['solved']:
        print('  differs', k, a[k]['solved'], b[k]['solved'], a[k].get('reason','')[:80], '|', b[k].get('reason','')[:80], a[k].get('duration'), b[k].get('duration'))
dd = [k for k in common if a[k].get('steps') == b[k].get('steps') and a[k].get('duration') != b[k].get('duration')]
print('same steps, other duration:', len(dd), [ (k, a[k]['duration'], b[k]['duration']) for k in dd][:5])
ta=[a[k]['planning_s'] for k in common]; tb=[b[k]['planning_s'] for k in common]
print('median planning s before %.2f after %.2f; max %.1f %.1f; per-pair median ratio after/before %.3f; total ratio %.3f' % (
    statistics.median(ta), statistics.median(tb), max(ta), max(tb), statistics.median([y/x for x,y in zip(ta,tb)]), sum(tb)/sum(ta)))
