"""Issue 20's motion targets from temporal.csv files (one scene and path each): per configuration
its rays a frame, per-frame FLIP and tPSNR against ssaa S = 2 without reuse on the same path
(the bench's ray_ratio_ssaa, flip_ratio_ssaa, tpsnr_minus_ssaa), marked where all three hold
(rays <= 0.35, FLIP <= 0.8, tPSNR >= +2 dB). Usage: motion_targets.py CSV..."""
import csv
import sys

for path in sys.argv[1:]:
    print(path)
    for r in csv.DictReader(open(path)):
        if r['method'] not in ('quad', 'tri', 'ssaa', 'rgss', 'classic'):
            continue
        rays, flip = float(r['ray_ratio_ssaa']), float(r['flip_ratio_ssaa'])
        tpsnr = float(r['tpsnr_minus_ssaa']) if r['tpsnr_minus_ssaa'] else float('nan')
        met = '  all three' if rays <= 0.35 and flip <= 0.8 and tpsnr >= 2 else ''
        print(f"  {r['method']:7s} {r['finest']:8s} L{r['levels']} tau {float(r['threshold']):.3f} "
              f"reuse {r['temporal']:5s} rays {rays:.2f} FLIP {flip:.2f} tPSNR {tpsnr:+.2f} dB{met}")
