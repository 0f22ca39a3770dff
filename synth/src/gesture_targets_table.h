// The compiled-in copy of data/corpus/gesture_targets.txt (a test keeps the two identical).
#pragma once

namespace viaface::synth {
inline constexpr const char* kGestureTargetsText = R"TABLE(# Articulatory targets of the simulated recording session's gestural model
# (synth/include/viaface/synth/gestural_model.h). One phone per line:
#   phone  dominance  bilabial(0|1)  posture=weight ...
# Postures are the face model's canonical ones: a i u e o open relaxed clenched; weights are
# normalised on use. Dominance > 1 resists coarticulation (bilabial closures, labiodentals,
# rounding); < 1 lets neighbours shape the lips (velars, /h/, schwa). The same table is compiled
# into DefaultGestureTable() (synth/src/gesture_targets_table.h); a test keeps the two equal.
#
# English: flite's ARPAbet, lower case.
pau 0.4 0 relaxed=1
aa  1.0 0 a=0.7 open=0.3
ae  1.0 0 a=0.6 e=0.4
ah  0.8 0 a=0.6 relaxed=0.4
ao  1.0 0 o=0.7 a=0.3
aw  1.0 0 a=0.5 o=0.3 u=0.2
ax  0.5 0 relaxed=0.5 a=0.3 e=0.2
axr 0.6 0 e=0.4 relaxed=0.4 o=0.2
ay  1.0 0 a=0.6 i=0.4
eh  1.0 0 e=1
er  0.8 0 o=0.4 e=0.3 relaxed=0.3
ey  1.0 0 e=0.6 i=0.4
ih  0.9 0 i=0.6 e=0.4
iy  1.0 0 i=1
ow  1.0 0 o=0.7 u=0.3
oy  1.0 0 o=0.7 i=0.3
uh  0.8 0 u=0.5 o=0.3 relaxed=0.2
uw  1.2 0 u=1
p   3.0 1 clenched=0.6 relaxed=0.4
b   3.0 1 relaxed=0.6 clenched=0.4
m   3.0 1 relaxed=0.8 clenched=0.2
f   2.0 0 clenched=0.6 i=0.4
v   2.0 0 clenched=0.5 i=0.3 relaxed=0.2
w   1.5 0 u=1
r   0.8 0 u=0.4 o=0.2 relaxed=0.4
y   0.8 0 i=1
l   0.6 0 e=0.5 relaxed=0.3 i=0.2
s   1.0 0 i=0.5 clenched=0.3 e=0.2
z   1.0 0 i=0.5 clenched=0.3 e=0.2
sh  1.2 0 u=0.4 i=0.3 clenched=0.3
zh  1.2 0 u=0.4 i=0.3 clenched=0.3
ch  1.2 0 u=0.4 i=0.3 clenched=0.3
jh  1.2 0 u=0.4 i=0.3 clenched=0.3
th  1.0 0 e=0.5 a=0.2 relaxed=0.3
dh  1.0 0 e=0.5 a=0.2 relaxed=0.3
t   0.6 0 e=0.5 relaxed=0.3 i=0.2
d   0.6 0 e=0.5 relaxed=0.3 i=0.2
n   0.6 0 e=0.5 relaxed=0.3 i=0.2
k   0.4 0 e=0.4 a=0.2 relaxed=0.4
g   0.4 0 e=0.4 a=0.2 relaxed=0.4
ng  0.4 0 e=0.4 a=0.2 relaxed=0.4
hh  0.2 0 relaxed=0.5 a=0.5
# Japanese: the front end's phonemes (japanese_front_end.h). /u/ is unrounded.
a   1.0 0 a=1
i   1.0 0 i=1
u   0.8 0 u=0.5 i=0.2 relaxed=0.3
e   1.0 0 e=1
o   1.0 0 o=1
a:  1.2 0 a=1
i:  1.2 0 i=1
u:  1.0 0 u=0.6 i=0.1 relaxed=0.3
e:  1.2 0 e=1
o:  1.2 0 o=1
ts  0.8 0 i=0.5 clenched=0.3 e=0.2
hy  0.4 0 i=0.6 relaxed=0.4
ky  0.5 0 i=0.6 relaxed=0.4
gy  0.5 0 i=0.6 relaxed=0.4
ny  0.6 0 i=0.6 relaxed=0.4
ry  0.6 0 i=0.6 relaxed=0.4
my  3.0 1 relaxed=0.8 clenched=0.2
by  3.0 1 relaxed=0.6 clenched=0.4
py  3.0 1 clenched=0.6 relaxed=0.4
j   1.2 0 u=0.3 i=0.4 clenched=0.3
h   0.2 0 relaxed=0.5 a=0.5
N   0.3 0 relaxed=0.7 a=0.3
Q   0.3 0 relaxed=0.6 clenched=0.4
)TABLE";
}  // namespace viaface::synth
