"""Issue 20's still-camera targets from temporal_frames.csv files (one scene each): frames 9-16
(indices 8-15) mean rays over classic's without reuse, and frame 16's FLIP over rgss's without
reuse (a still camera's frame 16 without reuse is its still frame). Usage: still_targets.py CSV..."""
import collections
import csv
import sys

for path in sys.argv[1:]:
    rows = list(csv.DictReader(open(path)))
    runs = collections.defaultdict(dict)
    for r in rows:
        key = (r['method'], r['finest'], r['threshold'], r['levels'], r['coverage'], r['temporal'])
        runs[key][int(r['frame'])] = r
    alone = {k[0]: v for k, v in runs.items() if k[5] == 'false'}
    classic_rays = float(alone['classic'][15]['rays'])
    rgss_flip = float(alone['rgss'][15]['flip_mean'])
    print(path, 'classic rays', classic_rays, 'still rgss FLIP', rgss_flip)
    for k, v in sorted(runs.items()):
        if k[5] != 'true':
            continue
        rays = sum(float(v[f]['rays']) for f in range(8, 16)) / 8 / classic_rays
        flip = float(v[15]['flip_mean'])
        met = '  both met' if rays <= 0.5 and flip / rgss_flip <= 0.5 else ''
        print(f"  {k[0]:8s} {k[1]:8s} tau {float(k[2]):.3f} L{k[3]} {k[4]:5s} "
              f"rays 9-16 {rays:.3f}  FLIP 16 {flip:.4f} = {flip / rgss_flip:.3f}x{met}")
