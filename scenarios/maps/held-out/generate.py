# Random rock maps for checking the planner on maps no rule was tuned on (docs/planning-evidence.md,
# "the hold rule"): python3 generate.py SEED N OUT.yaml (N convex rocks of 12-24 mm radius,
# 85 mm apart, none within 0.15 m of the start or goal, in the 2 m x 1 m tank).
import random, math, sys
seed=int(sys.argv[1]); n=int(sys.argv[2]); out=sys.argv[3]
rnd=random.Random(seed)
start=(0.15,0.5); goal=(1.85,0.5)
rocks=[]
tries=0
while len(rocks)<n and tries<100000:
    tries+=1
    x=rnd.uniform(0.3,1.7); y=rnd.uniform(0.08,0.92); r=rnd.uniform(0.012,0.024)
    if any(math.hypot(x-a,y-b)<r+rr+0.085 for a,b,rr in rocks): continue
    if min(math.hypot(x-start[0],y-start[1]),math.hypot(x-goal[0],y-goal[1]))<0.15: continue
    rocks.append((x,y,r))
with open(out,'w') as f:
    f.write(f"# {n} random rocks, seed {seed} (ipmc plan5 validation of the hold rule; not a shipped map)\n")
    f.write(f'description: "{n} random rocks, seed {seed}"\n')
    f.write("workspace: { x_min_m: 0.0, x_max_m: 2.0, y_min_m: 0.0, y_max_m: 1.0 }\n")
    f.write("vehicle: { length_m: 0.110, width_m: 0.014, min_turn_radius_m: 0.050 }\n")
    f.write("start: { x_m: 0.15, y_m: 0.50, heading_deg: 0 }\ngoal: { x_m: 1.85, y_m: 0.50, heading_deg: 0 }\nobstacles:\n")
    for k,(x,y,r) in enumerate(rocks):
        m=rnd.choice([5,6,7]); a0=rnd.uniform(0,2*math.pi)
        vs=[]
        for i in range(m):
            a=a0+2*math.pi*i/m+rnd.uniform(-0.2,0.2); rr=r*rnd.uniform(0.75,1.0)
            vs.append(f"[{x+rr*math.cos(a):.4f}, {y+rr*math.sin(a):.4f}]")
        f.write(f"  - name: rock {k}\n    vertices_m: [{', '.join(vs)}]\n")
