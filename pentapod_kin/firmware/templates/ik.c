/* Inverse kinematics of one leg in C float, the library's solve reworked for
 * a CPU without a floating-point unit.
 *
 * As on the host, the two acos of the leg-plane triangle are atan2(sin, cos)
 * with the sine from Heron's formula, and the femur angle is the argument of
 * one complex product: 3 arctangents, 3 divisions, 2 square roots. Here the
 * hip angle is taken in the body frame and shifted by the mount angle (the
 * rotation into the leg frame costs 4 products more than that one sum), the
 * arctangent is our own (one division, a degree-7 odd polynomial, its
 * quadrant from a table) and every comparison is an integer one on the bit
 * patterns of the floats: each float operation is a library call here. */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include "firmware.h"

#define SIGN 0x80000000ul
#define PI_F 3.14159265f
#define PI_4_F 0.785398163f
#define PI_2_F 1.57079633f
#define PI2_F 6.28318531f

/* lo / hi is reduced around pi/4 when the bit patterns of hi and lo differ by
 * less than this (about log2(1 / tan(pi/8)) in the exponent's units): then
 * |t| <= 0.4337 on both sides of the split. */
#define BIG_SPLIT 10620000ul

/* atan(t) = t (A0 + z (A1 + z (A2 + z A3))), z = t * t, |t| <= 0.4341:
 * within 1.8e-7 rad (minimax, float32 coefficients). */
#define ATAN_A0 0.999996662f
#define ATAN_A1 -0.333086848f
#define ATAN_A2 0.195073053f
#define ATAN_A3 -0.105052121f

/* Angle added to the reduced arctangent, by (y < 0, x < 0, |y| > |x|, big). */
static const float ATAN_BASE[16] = {
    0.0f, PI_4_F, PI_2_F, PI_4_F, PI_F, PI_F - PI_4_F, PI_2_F, PI_2_F + PI_4_F,
    -0.0f, -PI_4_F, -PI_2_F, -PI_4_F, -PI_F, -(PI_F - PI_4_F), -PI_2_F, -(PI_2_F + PI_4_F),
};

static uint32_t bits(float v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    return u;
}

static float from_bits(uint32_t u)
{
    float v;
    memcpy(&v, &u, sizeof v);
    return v;
}

/* An integer that orders like the float (both zeros are 0; NaN sorts past
 * the infinities, so a NaN angle is outside any limits). */
static int32_t order(float v)
{
    uint32_t u = bits(v);
    return (u & SIGN) ? -(int32_t)(u & ~SIGN) : (int32_t)u;
}

/* atan2(y, x) within 2.5e-7 rad for finite arguments; atan2(+-0, +-0) = 0. */
static float atan2_fast(float y, float x)
{
    uint32_t ax = bits(x) & ~SIGN, ay = bits(y) & ~SIGN;
    uint8_t swap = ay > ax;
    uint32_t uhi = swap ? ay : ax, ulo = swap ? ax : ay;
    if (uhi == 0)
        return 0.0f;
    float hi = from_bits(uhi), lo = from_bits(ulo);
    uint8_t big = uhi - ulo < BIG_SPLIT;
    float t = big ? (lo - hi) / (lo + hi) : lo / hi;
    float z = t * t;
    float p = t * (ATAN_A0 + z * (ATAN_A1 + z * (ATAN_A2 + z * ATAN_A3)));
    uint8_t xneg = (bits(x) & SIGN) != 0, yneg = (bits(y) & SIGN) != 0;
    /* pi/2 - a, pi - a and -a each flip the reduced angle's sign */
    if (swap ^ xneg ^ yneg)
        p = -p;
    uint8_t quadrant = (uint8_t)(yneg << 3 | xneg << 2 | swap << 1 | big);
    return (quadrant & 7) ? ATAN_BASE[quadrant] + p : p;
}

uint8_t ik_solve(uint8_t leg, float px, float py, float pz, float angles[3])
{
    const ik_leg_t *k = &IK_LEG[leg];
    float dx = px - k->hip_x, dy = py - k->hip_y;
    float ex = sqrtf(dx * dx + dy * dy) - k->coxa;
    float ey = k->hip_z - pz;
    float d2 = ex * ex + ey * ey;
    float cos_alpha = k->bc_sum - d2; /* times 2BC */
    float cos_c = k->bc_diff + d2;    /* times 2BD */
    /* out of reach, not finite, or at the hip: refused before any arctangent */
    if (!((bits(cos_alpha) & ~SIGN) <= bits(k->lim_cos_alpha)
          && bits(cos_c * cos_c) <= bits(k->lim_cos_c2 * d2) && order(d2) > 0))
        return 0;
    float heron = (d2 - k->bmc2) * (k->bpc2 - d2);
    float sin_both = order(heron) > 0 ? sqrtf(heron) : 0.0f;
    /* theta = atan2(x, y) in the leg frame = the body-frame angle minus the
     * mount angle, wrapped to (-pi, pi] */
    float theta = atan2_fast(dx, dy) + k->mount;
    if (order(theta) > order(PI_F))
        theta -= PI2_F;
    else if (order(theta) <= order(-PI_F))
        theta += PI2_F;
    float alpha = atan2_fast(sin_both, cos_alpha);
    float c_plus_e = atan2_fast(cos_c * ex + sin_both * ey, cos_c * ey - sin_both * ex);
    /* c is in [0, pi] and e = atan2(ex, ey) in (-pi, pi]: a negative sum is
     * 2 pi short when e > 0 with c + e > pi, which needs ex >= 0 and
     * (ey < 0 or cos_c < 0) */
    uint8_t wrap = (bits(c_plus_e) & SIGN) && !(bits(ex) & SIGN)
                   && ((bits(ey) | bits(cos_c)) & SIGN);
    float phi = (wrap ? -PI_2_F : PI_2_F + PI_F) - c_plus_e;
    angles[0] = theta;
    angles[1] = phi;
    angles[2] = alpha;
    const float *lim = k->limits;
    return order(theta) >= order(lim[0]) && order(theta) <= order(lim[1])
           && order(phi) >= order(lim[2]) && order(phi) <= order(lim[3])
           && order(alpha) >= order(lim[4]) && order(alpha) <= order(lim[5]);
}
