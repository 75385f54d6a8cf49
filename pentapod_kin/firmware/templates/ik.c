/* Inverse kinematics of one leg in C float, the library's solve reworked for
 * a CPU without a floating-point unit (each float operation is a library
 * call here, a division or a square root about 500 cycles).
 *
 * As on the host, the two acos of the leg-plane triangle are atan2(sin, cos)
 * with the sine from Heron's formula, and the femur angle is the argument of
 * one complex product: 3 arctangents, 2 divisions, 2 square roots. Here the
 * hip angle is taken in the body frame and shifted by the mount angle (the
 * rotation into the leg frame costs 4 products more than that one sum); the
 * arctangent is our own: the point folded into the first octant, then one
 * division and a straight line per segment from a table in flash (config.c),
 * the segment picked by the float's bits; the knee angle's point lies on a
 * circle of known radius (2BC), so it takes an arcsine line instead and no
 * division; each octant's base angle is folded into a constant the angle adds
 * anyway; and every comparison is an integer one on the bit patterns. */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <avr/pgmspace.h>
#include "firmware.h"

#define SIGN 0x80000000ul
#define PI_F 3.14159265f
#define PI_2_F 1.57079633f
#define PI2_F 6.28318531f

/* Angle added to the reduced angle a in [0, pi/4], by (y < 0, x < 0, |y| > |x|). */
static const float OCTANT_BASE[8] = {
    0.0f, PI_2_F, PI_F, PI_2_F, -0.0f, -PI_2_F, -PI_F, -PI_2_F,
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

/* The point (x, y) folded into the first octant: the smaller and the larger
 * of |x| and |y|, and the octant as (y < 0, x < 0, |y| > |x|). */
typedef struct {
    float lo, hi;
    uint8_t octant;
} folded_t;

static folded_t fold(float y, float x)
{
    uint32_t ax = bits(x) & ~SIGN, ay = bits(y) & ~SIGN;
    uint8_t swap = ay > ax;
    folded_t f;
    f.lo = from_bits(swap ? ax : ay);
    f.hi = from_bits(swap ? ay : ax);
    f.octant = (uint8_t)(((bits(y) & SIGN) ? 4 : 0) | ((bits(x) & SIGN) ? 2 : 0) | swap);
    return f;
}

/* The high and low 16 bits of a float's pattern (avr-gcc shifts a 32-bit
 * value by a variable or odd count in a loop; by 16 it moves registers). */
static uint16_t high16(uint32_t b)
{
    return (uint16_t)(b >> 16);
}

/* a0 + a1 u from row seg of a table in flash */
static inline __attribute__((always_inline)) float table_line(const float (*table)[2],
                                                              uint16_t seg, float u)
{
    return pgm_read_float(&table[seg][0]) + pgm_read_float(&table[seg][1]) * u;
}

/* atan(t) for t in [0, 1] within 7e-7 rad: a line per segment of ATAN_TABLE,
 * by the exponent and top ATAN_BITS (7) mantissa bits past 2^SEGMENT_EXP; t
 * itself below that. */
static float atan_01(float t)
{
    uint32_t b = bits(t);
    uint16_t high = high16(b);
    if (high < (uint16_t)((127 + SEGMENT_EXP) << 7))
        return t;
    uint16_t seg = high - (uint16_t)((127 + SEGMENT_EXP) << 7);
    if (seg >= ATAN_SEGMENTS)
        seg = ATAN_SEGMENTS - 1;
    return table_line(ATAN_TABLE, seg, t);
}

/* asin(u) for u in [0, 1/sqrt(2)] within 6e-7 rad, the same way with
 * ASIN_BITS (8) mantissa bits. */
static float asin_low(float u)
{
    uint32_t b = bits(u);
    uint16_t high = high16(b);
    if (high < (uint16_t)((127 + SEGMENT_EXP) << 7))
        return u;
    uint16_t seg = (uint16_t)(high << 1 | (uint16_t)b >> 15)
                   - (uint16_t)((127 + SEGMENT_EXP) << 8);
    if (seg >= ASIN_SEGMENTS)
        seg = ASIN_SEGMENTS - 1;
    return table_line(ASIN_TABLE, seg, u);
}

/* The reduced angle a in [0, pi/4] with the sign it has in its octant's angle
 * (pi/2 - a, pi - a and -a each flip it): the angle is OCTANT_BASE[octant]
 * plus this, or another table's entry for the octant plus this. */
static float signed_reduced(float a, uint8_t o)
{
    return ((o ^ o >> 1 ^ o >> 2) & 1) ? from_bits(bits(a) ^ SIGN) : a;
}

/* atan2(y, x) = OCTANT_BASE[*octant] + the result, within 7e-7 rad for finite
 * arguments; (+-0, +-0) gives 0 in octant 0: one division, one product, one
 * sum. */
static float atan2_reduced(float y, float x, uint8_t *octant)
{
    folded_t f = fold(y, x);
    if (bits(f.hi) == 0) {
        *octant = 0;
        return 0.0f;
    }
    *octant = f.octant;
    return signed_reduced(atan_01(f.lo / f.hi), f.octant);
}

/* atan2(y, x) for a point whose distance from the origin is 1 / inv_r, y >= 0,
 * within 6e-7 rad: asin of the smaller coordinate over the distance (at most
 * 1/sqrt(2)), no division. */
static float atan2_on_circle(float y, float x, float inv_r)
{
    folded_t f = fold(y, x);
    float a = signed_reduced(asin_low(f.lo * inv_r), f.octant);
    return (f.octant & 3) ? OCTANT_BASE[f.octant] + a : a;
}

/* phi = 3 pi / 2 - (c + e), or -pi / 2 - (c + e) when that sum is 2 pi short:
 * those constants less OCTANT_BASE, by (short, octant). */
static const float PHI_BASE[16] = {
    PI_2_F + PI_F, PI_F, PI_2_F, PI_F, PI_2_F + PI_F, 2 * PI_F, 5 * PI_2_F, 2 * PI_F,
    -PI_2_F, -PI_F, -3 * PI_2_F, -PI_F, -PI_2_F, 0.0f, PI_2_F, 0.0f,
};

uint8_t ik_solve(uint8_t leg, float px, float py, float pz, float angles[3])
{
    const ik_leg_t *k = &IK_LEG[leg];
    float dx = px - k->hip_x, dy = py - k->hip_y;
    float ex = sqrtf(dx * dx + dy * dy) - k->coxa;
    float ey = k->hip_z - pz;
    float d2 = ex * ex + ey * ey;
    /* out of reach, not finite, or at the hip: refused before any arctangent.
     * |cos alpha| <= 1 and |cos c| <= 1 are both the triangle inequality
     * |B - C| <= D <= B + C, so one range of d2 (>= 0 or NaN here; the clamp
     * and d2 > 0 in its ends) tests both without a product */
    if (!(bits(d2) >= bits(k->d2_lo) && bits(d2) <= bits(k->d2_hi)))
        return 0;
    float cos_alpha = k->bc_sum - d2; /* times 2BC */
    float cos_c = k->bc_diff + d2;    /* times 2BD */
    float heron = (d2 - k->bmc2) * (k->bpc2 - d2);
    float sin_both = order(heron) > 0 ? sqrtf(heron) : 0.0f;
    /* theta = atan2(x, y) in the leg frame = the body-frame angle minus the
     * mount angle, wrapped to (-pi, pi]: the octant's angle and the mount
     * angle are one sum in the leg's table */
    uint8_t octant;
    float theta = atan2_reduced(dx, dy, &octant);
    theta += k->theta_base[octant];
    if (order(theta) > order(PI_F))
        theta -= PI2_F;
    else if (order(theta) <= order(-PI_F))
        theta += PI2_F;
    /* (sin_both, cos_alpha) is 2BC (cos, sin) of alpha: on a known circle */
    float alpha = atan2_on_circle(sin_both, cos_alpha, k->inv_2bc);
    float a = atan2_reduced(cos_c * ex + sin_both * ey, cos_c * ey - sin_both * ex, &octant);
    /* c + e is OCTANT_BASE[octant] + a. c is in [0, pi] and e = atan2(ex, ey)
     * in (-pi, pi]: a negative sum (octants 4-7) is 2 pi short when e > 0
     * with c + e > pi, which needs ex >= 0 and (ey < 0 or cos_c < 0) */
    uint8_t wrap = (octant & 4) && !(bits(ex) & SIGN) && ((bits(ey) | bits(cos_c)) & SIGN);
    float phi = PHI_BASE[wrap << 3 | octant] - a;
    angles[0] = theta;
    angles[1] = phi;
    angles[2] = alpha;
    const int32_t *lim = k->limits;
    int32_t ot = order(theta), op = order(phi), oa = order(alpha);
    return ot >= lim[0] && ot <= lim[1] && op >= lim[2] && op <= lim[3] && oa >= lim[4]
           && oa <= lim[5];
}
