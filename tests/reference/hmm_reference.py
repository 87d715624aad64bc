#!/usr/bin/env python3
"""Independent reference values for tests/model/hmm_kernels_test.cpp and emission_test.cpp.

Pure Python (no numpy), brute force: the likelihood is the sum over all n^T state paths, the
Viterbi path the best of them, gamma and the expected transition counts their weighted
marginals. Shares no code with duet. Run: python3 hmm_reference.py > hmm_reference_output.txt
"""
import itertools
import math

# A 3-state model over T = 6 frames; emission probabilities b_j(o_t) given directly.
PI = [0.5, 0.3, 0.2]
A = [[0.80, 0.15, 0.05],
     [0.10, 0.70, 0.20],
     [0.25, 0.25, 0.50]]
B = [[0.60, 0.10, 0.02],
     [0.50, 0.20, 0.05],
     [0.05, 0.60, 0.10],
     [0.01, 0.30, 0.40],
     [0.02, 0.05, 0.70],
     [0.30, 0.30, 0.30]]
n, T = len(PI), len(B)


def path_probability(path):
    p = PI[path[0]] * B[0][path[0]]
    for t in range(1, T):
        p *= A[path[t - 1]][path[t]] * B[t][path[t]]
    return p


paths = list(itertools.product(range(n), repeat=T))
probs = [path_probability(q) for q in paths]
total = sum(probs)
best = max(range(len(paths)), key=lambda k: probs[k])
gamma = [[sum(p for q, p in zip(paths, probs) if q[t] == j) / total for j in range(n)]
         for t in range(T)]
xi = [[sum(p for q, p in zip(paths, probs) for t in range(T - 1) if q[t] == i and q[t + 1] == j)
       / total for j in range(n)] for i in range(n)]
# log alpha_t(j) = log sum over paths of the first t+1 frames ending in j
alpha = []
for t in range(T):
    row = []
    for j in range(n):
        s = 0.0
        for q in itertools.product(range(n), repeat=t + 1):
            if q[-1] != j:
                continue
            p = PI[q[0]] * B[0][q[0]]
            for s_ in range(1, t + 1):
                p *= A[q[s_ - 1]][q[s_]] * B[s_][q[s_]]
            s += p
        row.append(math.log(s))
    alpha.append(row)

print("log_likelihood %.17g" % math.log(total))
print("viterbi_path " + " ".join(str(s) for s in paths[best]))
print("viterbi_log_score %.17g" % math.log(probs[best]))
for t in range(T):
    print("gamma %d " % t + " ".join("%.17g" % g for g in gamma[t]))
for i in range(n):
    print("xi_sum %d " % i + " ".join("%.17g" % x for x in xi[i]))
for t in range(T):
    print("log_alpha %d " % t + " ".join("%.17g" % a for a in alpha[t]))

# A 2-D Gaussian log-density by the closed-form 2x2 inverse and determinant.
mu = [1.0, -2.0]
S = [[2.0, 0.6], [0.6, 1.0]]
det = S[0][0] * S[1][1] - S[0][1] * S[1][0]
inv = [[S[1][1] / det, -S[0][1] / det], [-S[1][0] / det, S[0][0] / det]]
for x in ([1.0, -2.0], [0.5, 0.3], [-3.0, 4.0]):
    d = [x[0] - mu[0], x[1] - mu[1]]
    m = sum(d[a] * inv[a][b] * d[b] for a in range(2) for b in range(2))
    print("gaussian2d %.17g %.17g %.17g" % (x[0], x[1],
                                            -0.5 * (2 * math.log(2 * math.pi) + math.log(det) + m)))
