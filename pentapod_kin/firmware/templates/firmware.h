/* Shared declarations of the pentapod servo firmware (ATmega2560, 16 MHz).
 * config.h holds the robot's constants; it is generated from the Robot and
 * its ServoMap, everything else is the same for every robot. */
#ifndef FIRMWARE_H
#define FIRMWARE_H

#include <stdint.h>

/* One leg's inverse-kinematics constants (see ik.c), float. */
typedef struct {
    float hip_x, hip_y, hip_z, mount, coxa; /* mount angle in (-pi, pi] */
    float bc_sum, bc_diff, bmc2, bpc2, lim_cos_alpha, lim_cos_c2;
    float limits[6]; /* theta, phi, alpha: low, high */
} ik_leg_t;

#include "config.h"

/* Timer 1 counts 0.5 us ticks (16 MHz / 8) from 0 to FRAME_TICKS - 1. */
#define FRAME_TICKS 40000u

/* One pin fall: the low byte of its tick, then PORTA and PORTC after it. */
typedef struct {
    uint8_t tick_lo;
    uint8_t port_a;
    uint8_t port_c;
} event_t;

/* One gap interrupt: armed at compare, it plays count events from first. */
typedef struct {
    uint16_t compare;
    uint8_t first;
    uint8_t count;
} group_t;

/* What the gap interrupts play in one 20 ms frame: the rise, then the falls. */
typedef struct {
    uint8_t n_groups;
    group_t group[N_CH + 1];
    event_t event[N_CH + 1];
} schedule_t;

/* Counts of what the link has seen; they only grow (wrap at 65536). */
typedef struct {
    uint16_t accepted;
    uint16_t garbage_bytes;
    uint16_t bad_crc;
    uint16_t bad_count;
    uint16_t repeated;
    uint16_t stale;
    uint16_t out_of_range;
    uint16_t refused_legs;
    uint16_t overrun;
} link_counts_t;

/* pwm.c */
void pwm_init(void);
void pwm_play(const uint16_t *width_us, uint16_t has);
uint8_t pwm_take_limp(void);

/* link.c */
void link_init(void);
void link_poll(void);
extern link_counts_t link_counts;

/* ik.c: 1 with the angles when the foot is reachable inside the joint limits. */
uint8_t ik_solve(uint8_t leg, float px, float py, float pz, float angles[3]);

#endif
