"""Writes examples/ufu_amb_rig.toml from the facts of ROSS 3.1.0's amb_models.py (see its header
for what differs from ROSS).  Run: python ufu_amb_rig_toml.py examples/ufu_amb_rig.toml
"""
import numpy as np
from math import pi, degrees
Li = [0.0,0.012,0.032,0.052,0.072,0.092,0.112,0.1208,0.12724,0.13475,0.14049,0.14689,0.15299,0.159170,0.16535,0.180350,0.1905,0.2063,0.2221,0.2379,0.2537,0.2695,0.2853,0.3011,0.3169,0.3243,0.3363,0.358,0.364,0.3705,0.3825,0.3986,0.4147,0.4308,0.4469,0.4630,0.4791,0.4952,0.5113,0.5274,0.5356,0.5457,0.5607,0.5669,0.5731,0.5792,0.5856,0.5913,0.5989,0.6053,0.6141,0.6341,0.6461]
Li = [round(x, 4) for x in Li]
L = [round(Li[i+1]-Li[i], 10) for i in range(len(Li)-1)]
od = [0.0]*52
od[0]=6.35; od[1:5]=[32]*4; od[5:14]=[34.8]*9; od[14:16]=[49.9]*2; od[16:27]=[19.05]*11
od[27:29]=[54]*2; od[29:40]=[19.05]*11; od[40:42]=[49.9]*2; od[42:51]=[34.8]*9; od[51]=6.35
out=[]
w=out.append
w('''# The UFU AMB test rig (LMEst, Federal University of Uberlandia), after ROSS's model in
# ross/bearings/magnetic/amb_models.py, rotor_example_amb_complex_controllers (petrobras/ross,
# ROSS 3.1.0; model details: doi.org/10.14393/ufu.di.2015.186). Carried over exactly: the 53 node
# positions (rounded to 0.1 mm as ROSS does), the 52 element diameters, the two materials, the
# three central disks and sixteen lamination disks (from their geometry), the AMB stations
# (nodes 12 and 43), gap, bias and pole angle, and the structure of the controllers c_13 and c_24
# (PI, two lead-lags, two biquads, in A/m) as transfer functions. NOT as in ROSS 3.1.0 (see
# BENCHMARKS.md, "UFU rig sensitivity vs ROSS"): (1) coil_turns x pole_area: ROSS has nw = 138,
# ag = 470.3 mm^2, so k_i = 55.73 N/A and |k_s| = 129.0 kN/m; here N^2 A is twice that (k_i =
# 111.47 N/A, k_s = 258.0 kN/m); (2) the controller gains: ROSS's c_13 carries 0.0062 twice and
# c_24 0.0046 twice (high-frequency gains 263.46 and 825.24 A/m), here once (42493.5 and 179400
# A/m); (3) ROSS's time simulation applies F = k_i u + k_s x with its k_s < 0, a restoring spring,
# where here (and in ROSS's own bearing coefficients k_eq = k_s + k_i C) k_s destabilises: ROSS's
# numbers with that sign do not levitate the rotor (closed-loop pole at +247.6 1/s). ROSS's shaft
# damping (alpha = 2.5, beta = 1e-4) has no counterpart here. Sensors are collocated with the
# AMBs (ROSS's magnetic bearing element measures at its own node). The rig is horizontal.

[rotor]
name = "ufu_amb_rig"
description = "UFU AMB test rig (ROSS rotor_example_amb_complex_controllers): 52 elements, 0.646 m, 2 AMBs"
orientation = "horizontal"

[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 1.9e11
poisson_ratio = 0.3

[[material]]
name = "lamination"
density = 7700.0
youngs_modulus = 2.0e11
poisson_ratio = 0.31
''')
for i,(l,d) in enumerate(zip(L,od)):
    w(f'''[[shaft]] # element {i}, nodes {i}-{i+1}
length = {l!r}
outer_diameter = {d*1e-3!r}
material = "steel"
elements = 1
''')
central=[(27,0.004),(28,0.007),(29,0.014)]
for n,wd in central:
    w(f'''[[disk]]
name = "disk_n{n}"
z = {Li[n]!r}
width = {wd!r}
outer_diameter = 0.12
inner_diameter = 0.054
material = "steel"
''')
lam_nodes=[6,7,8,9,10,11,12,13,43,44,45,46,47,48,49,50]
lam_w=[0.0088,0.0064,0.0075,0.0057,0.0064,0.0061,0.0062,0.0062,0.0062,0.0062,0.0061,0.0064,0.0057,0.0075,0.0064,0.0088]
for n,wd in zip(lam_nodes,lam_w):
    w(f'''[[disk]]
name = "lamination_n{n}"
z = {Li[n]!r}
width = {wd!r}
outer_diameter = 0.0498
inner_diameter = 0.0348
material = "lamination"
''')
alpha_deg = degrees(0.392)
for name,n in [("AMB1",12),("AMB2",43)]:
    w(f'''[[amb]] # node {n}: 276 turns, pole area 235.15 mm^2, gap 0.432 mm, bias 1 A, half pole angle 0.392 rad
name = "{name}"
z = {Li[n]!r}
coil_turns = 276.0
pole_area = 235.15e-6
air_gap = 0.432e-3
bias_current = 1.0
pole_angle_deg = {alpha_deg!r}
''')
for name,n in [("S1",12),("S2",43)]:
    w(f'''[[sensor]]
name = "{name}"
z = {Li[n]!r}
''')
def tf(gain, zeros_real, poles_real, bq_num, bq_den, pi_zero):
    num=np.poly1d([1.0, pi_zero]); den=np.poly1d([1.0, 0.0])
    for z in zeros_real: num=num*np.poly1d([1.0,z])
    for p in poles_real: den=den*np.poly1d([1.0,p])
    for b in bq_num: num=num*np.poly1d(b)
    for b in bq_den: den=den*np.poly1d(b)
    return gain, list(num.coeffs), list(den.coeffs)
g13,n13,d13 = tf(1e6*0.0062*0.4*(400/77)*(409/124), [77*2*pi,124*2*pi],[400*2*pi,409*2*pi],
    [[1,371.964570185032,5404595.37003653],[1,282.743338823081,22206609.9024511]],
    [[1,1301.87599564761,3095107.94018162],[1,1337.06183336782,17458343.225087]],46.0)
g24,n24,d24 = tf(1e6*0.0046*2*(75/25)*(1690/260), [25*2*pi,260*2*pi],[75*2*pi,1690*2*pi],
    [[1,1468.38040628787,3206634.46991393],[1,1357.16802635079,6316546.81669719]],
    [[1,931.168062524015,3206634.46991393],[1,1240.30077963725,8720782.44880256]],35.0)
fmt=lambda v: "[" + ", ".join(repr(float(x)) for x in v) + "]"
w(f'''# Controllers (A/m; ROSS gives them in A/um, times 1e6). c_13 on AMB1:
#   2480 (s + 46)/s · (400/77)(s + 2π 77)/(s + 2π 400) · (409/124)(s + 2π 124)/(s + 2π 409)
#   · (s² + 371.964570185032 s + 5404595.37003653)/(s² + 1301.87599564761 s + 3095107.94018162)
#   · (s² + 282.743338823081 s + 22206609.9024511)/(s² + 1337.06183336782 s + 17458343.225087)
# c_24 on AMB2:
#   9200 (s + 35)/s · (75/25)(s + 2π 25)/(s + 2π 75) · (1690/260)(s + 2π 260)/(s + 2π 1690)
#   · (s² + 1468.38040628787 s + 3206634.46991393)/(s² + 931.168062524015 s + 3206634.46991393)
#   · (s² + 1357.16802635079 s + 6316546.81669719)/(s² + 1240.30077963725 s + 8720782.44880256)
# expanded below (monic numerator and denominator, highest power first; gain = the constants).
[controller.amb.AMB1]
kind = "transfer"
gain = {g13!r}
numerator = {fmt(n13)}
denominator = {fmt(d13)}

[controller.amb.AMB2]
kind = "transfer"
gain = {g24!r}
numerator = {fmt(n24)}
denominator = {fmt(d24)}
''')
open(__import__('sys').argv[1] if len(__import__('sys').argv) > 1 else 'ufu_amb_rig.toml','w').write("\n".join(out))
