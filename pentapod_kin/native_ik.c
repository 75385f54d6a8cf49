/* Inverse kinematics of every leg of n poses, the library's equations in a plain C loop.
 *
 * The baseline of pentapod_kin.native: the repaired equations 1-12 of the design report,
 * compiled with the system's C compiler at -O3 -march=native -ffast-math and linked to libm.
 * It checks no joint limits and writes no NaN marks (an unreachable foot gives whatever
 * acos of an argument outside [-1, 1] gives), so it does less work than pentapod_kin.inverse.
 *
 * feet, out: n * legs * 3 doubles, (pose, leg, xyz) in the body frame / (theta, phi, alpha).
 * hip: legs * 3 doubles; cg, sg: cos and sin of each leg's mount angle; A, B, C: coxa,
 * femur, tibia lengths.
 */
#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

void ik_c(const double *feet, double *out, long n, int legs, const double *hip,
          const double *cg, const double *sg, double A, double B, double C) {
    for (long k = 0; k < n; k++) {
        for (int i = 0; i < legs; i++) {
            const double *f = feet + (k * legs + i) * 3;
            double *o = out + (k * legs + i) * 3;
            double dx = f[0] - hip[3 * i], dy = f[1] - hip[3 * i + 1];
            double x = cg[i] * dx + sg[i] * dy, y = -sg[i] * dx + cg[i] * dy; /* eq. 13 */
            double th = atan2(x, y);                                         /* eq. 1 */
            double ex = sqrt(x * x + y * y) - A, ey = hip[3 * i + 2] - f[2]; /* signed E_x */
            double d2 = ex * ex + ey * ey, d = sqrt(d2);                     /* D */
            double al = acos((B * B + C * C - d2) / (2 * B * C));            /* eq. 4 */
            double c = acos((B * B + d2 - C * C) / (2 * B * d));             /* law of cosines */
            double e = atan2(ex, ey);                                        /* eq. 11 */
            o[0] = th;
            o[1] = 1.5 * M_PI - c - e;                                       /* eq. 12 */
            o[2] = al;
        }
    }
}
