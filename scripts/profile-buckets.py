#!/usr/bin/python3
"""Groups a flat perf profile by kind of work (docs/performance.md):

    perf record -F 2000 -o perf.data build/experiments/duet run --instances i20.json --methods search \
        --workers 1 --no-progress --out r.jsonl
    perf report -i perf.data --no-children --sort dso,symbol --stdio -g none | grep -v '^#' | grep % > flat.txt
    /usr/bin/python3 scripts/profile-buckets.py flat.txt

Each symbol goes to the first kind whose pattern matches its name (or its library).
"""
import re, sys
rows=[]
for line in open(sys.argv[1]):
    m=re.match(r'\s*([\d.]+)%\s+(\S+)\s+\[\.\]\s+(.*?)\s*$', line)
    if not m:
        m=re.match(r'\s*([\d.]+)%\s+(\S+)\s+\[k\]\s+(.*?)\s*$', line)
        if not m: continue
    rows.append((float(m.group(1)), m.group(2), m.group(3)))
B=[
 ('collision: FCL broad phase (AABB tree, AABB overlap/update)', r'AABB|dynamic_AABB|DynamicAABBTree|setTransform|computeAABB|getAABB|collisionRecurse'),
 ('collision: FCL narrow phase (GJK, box/cylinder/capsule tests)', r'GJK|ccd|gjk|fcl::detail|fcl::collide|ShapeCollide|Capsule|Cylinder|fcl::'),
 ('collision: own capsule tests and bookkeeping (CollisionWorld, QueryCheck)', r'CollisionWorld|segment_distance2|capsules_touch|QueryCheck|make_contact|collide_callback'),
 ('forward kinematics for checks (link_frames, sin/cos, transforms)', r'link_frames|sincos|__sin|__cos|transform_transform_product|Transform<'),
 ('IK (closed form, q7 sweep)', r'panda_ik|ik_closed_form|IkSolver|closed_form'),
 ('RRTConnect and nearest neighbours (OMPL)', r'ompl::'),
 ('shortcutting', r'shortcut'),
 ('timing (Ceres, the spline cost, QR)', r'ceres|Ceres|TimingCost|TimingResiduals|knot_|gebp_kernel|gemm_pack|llt_inplace|__ieee754_log|Householder|householder|time_param|spline|Spline|exp_fma|__ieee754_exp|pow_fma'),
 ('task planning (T-graph, CGAL, allocation)', r'TGraph|Clutter|CGAL|segment_blocked|Allocator|allocation|Sequencer|mpfr|gmp'),
 ('memory, JSON and the rest', r'.'),
]
acc={b[0]:0.0 for b in B}
for pct,dso,sym in rows:
    for name,rx in B:
        if re.search(rx, sym) or (name.startswith('RRTConnect') and 'libompl' in dso) or (name.startswith('collision: FCL narrow') and 'libfcl' in dso) or (name.startswith('timing') and 'libceres' in dso):
            acc[name]+=pct; break
tot=sum(acc.values())
for name,_ in B: print(f'| {name} | {acc[name]:.1f} % |')
print('total', round(tot,1))
