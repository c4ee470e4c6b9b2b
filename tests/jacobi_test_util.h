/* jacobi_test_util.h: the tests' independent eigen-solver for symmetric 3x3 matrices, cyclic
 * Jacobi rotations in double; a reference for the kernels' closed forms (aniso.c, frame.c),
 * shared by test_aniso_kernel and test_aniso. */
#ifndef BLOBCAST_TESTS_JACOBI_TEST_UTIL_H
#define BLOBCAST_TESTS_JACOBI_TEST_UTIL_H

#include <math.h>
#include <stddef.h>

/* Cyclic Jacobi on a symmetric 3x3 a (overwritten): eigenvalues e (unordered) and, when v is
 * not NULL, the eigenvectors as the columns of v. */
static inline void jacobi3(double a[3][3], double e[3], double v[3][3])
{
    if (v)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                v[i][j] = i == j;
    for (int sweep = 0; sweep < 64; sweep++) {
        double off = fabs(a[0][1]) + fabs(a[0][2]) + fabs(a[1][2]);
        double diag = fabs(a[0][0]) + fabs(a[1][1]) + fabs(a[2][2]);
        if (off <= 1e-15 * diag || off == 0.0)
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (a[p][q] == 0.0)
                    continue;
                double th = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                double t = (th >= 0 ? 1.0 : -1.0) / (fabs(th) + sqrt(th * th + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < 3; k++) { /* columns p, q */
                    double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) { /* rows p, q */
                    double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                if (v)
                    for (int k = 0; k < 3; k++) {
                        double vkp = v[k][p], vkq = v[k][q];
                        v[k][p] = c * vkp - s * vkq;
                        v[k][q] = s * vkp + c * vkq;
                    }
            }
    }
    for (int i = 0; i < 3; i++)
        e[i] = a[i][i];
}

#endif
