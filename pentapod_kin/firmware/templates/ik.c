/* Inverse kinematics of one leg in C float, the library's branch-light solve.
 *
 * The two acos of the leg-plane triangle are taken as atan2(sin, cos) with
 * the sine from Heron's formula, and the femur angle comes from the argument
 * of one complex product, so a leg costs 3 arctangents, 3 divisions and 2
 * square roots. The arctangent is our own: one division and a degree-5
 * polynomial on |t| <= tan(pi/8), within 1.7e-7 rad. */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include "firmware.h"

#define PI_F 3.14159265f
#define PI_4_F 0.785398163f
#define PI_2_F 1.57079633f
#define PI3_4_F 2.35619449f
#define PI3_2_F 4.71238898f
#define PI2_F 6.28318531f
#define TAN_PI_8_F 0.414213562f

/* atan(t) = t + t z (A0 + z (A1 + z A2)), z = t * t, |t| <= tan(pi/8). */
#define ATAN_A0 -0.333228916f
#define ATAN_A1 0.196702406f
#define ATAN_A2 -0.110536806f

static uint32_t bits(float v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    return u;
}

/* atan2(y, x) within 2e-7 rad; atan2(0, 0) = 0. Magnitudes are compared as
 * the integers of their bit patterns (same order for non-negative floats). */
static float atan2_fast(float y, float x)
{
    uint32_t ux = bits(x) & 0x7FFFFFFFul, uy = bits(y) & 0x7FFFFFFFul;
    uint8_t swap = uy > ux;
    float hi = fabsf(swap ? y : x), lo = fabsf(swap ? x : y);
    uint8_t big = lo > TAN_PI_8_F * hi;
    float t = 0.0f;
    if (ux | uy)
        t = big ? (lo - hi) / (lo + hi) : lo / hi;
    float z = t * t;
    float a = t + t * z * (ATAN_A0 + z * (ATAN_A1 + z * ATAN_A2));
    if (big)
        a += PI_4_F;
    if (swap)
        a = PI_2_F - a;
    if (bits(x) & 0x80000000ul)
        a = PI_F - a;
    return (bits(y) & 0x80000000ul) ? -a : a;
}

uint8_t ik_solve(uint8_t leg, float px, float py, float pz, float angles[3])
{
    const ik_leg_t *k = &IK_LEG[leg];
    float dx = px - k->hip_x, dy = py - k->hip_y;
    float x = k->cos_mount * dx + k->sin_mount * dy; /* leg frame */
    float y = k->cos_mount * dy - k->sin_mount * dx;
    float ex = sqrtf(x * x + y * y) - k->coxa;
    float ey = k->hip_z - pz;
    float d2 = ex * ex + ey * ey;
    float cos_alpha = k->bc_sum - d2; /* times 2BC */
    float cos_c = k->bc_diff + d2;    /* times 2BD */
    if (!(fabsf(cos_alpha) <= k->lim_cos_alpha && cos_c * cos_c <= k->lim_cos_c2 * d2
          && d2 > 0.0f))
        return 0; /* out of reach (or not finite) */
    float heron = (d2 - k->bmc2) * (k->bpc2 - d2);
    float sin_both = heron > 0.0f ? sqrtf(heron) : 0.0f;
    float theta = atan2_fast(x, y);
    float alpha = atan2_fast(sin_both, cos_alpha);
    float c_plus_e = atan2_fast(cos_c * ex + sin_both * ey, cos_c * ey - sin_both * ex);
    /* c in [0, pi], e in (-pi, pi]: their quadrants pick the 2 pi branch */
    float guess = (cos_c >= 0.0f ? PI_4_F : PI3_4_F)
                  + copysignf(ey >= 0.0f ? PI_4_F : PI3_4_F, ex);
    if (guess - c_plus_e > PI_F)
        c_plus_e += PI2_F;
    else if (guess - c_plus_e < -PI_F)
        c_plus_e -= PI2_F;
    float phi = PI3_2_F - c_plus_e;
    angles[0] = theta;
    angles[1] = phi;
    angles[2] = alpha;
    const float *lim = k->limits;
    return theta >= lim[0] && theta <= lim[1] && phi >= lim[2] && phi <= lim[3]
           && alpha >= lim[4] && alpha <= lim[5];
}
