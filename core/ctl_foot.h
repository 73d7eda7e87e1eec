/* ctl_foot.h - footsteps on terrain for the controller (prefix foot_): where a planned
 * footstep may stand, and what a swinging foot must clear. Pure height queries on
 * core/terrain; internal to the controller.
 */
#ifndef CORE_CTL_FOOT_H
#define CORE_CTL_FOOT_H

#include "feat.h"
#include "terrain.h"

/* Sole extent along the foot, relative to the ankle's ground point (m): heel behind, toe ahead. */
#define FOOT_HEEL_BACK 0.05
#define FOOT_TOE_AHEAD 0.21

/* Moves a planned footstep (ankle ground point, in and out: next[0], next[2]; next[1] is set to
 * the ground height there) along the walking direction dir (heading, rad) so that the whole
 * sole stands on one level surface (a tread, a box top, the floor), by the smallest shift;
 * where the surface is shorter than the sole, the sole is centred on it. */
void foot_place(const terrain *t, double dir, double next[3]);

/* Sets p[1] to the ground height under the sole of a foot at ankle point p (x, z). */
void foot_place_keep(const terrain *t, double p[3]);

/* Highest ground under a swinging sole at ankle point p and just ahead of it along dir (the
 * toe leads over a nosing). */
double foot_swept_height(const terrain *t, const double p[3], double dir);

/* Horizontal ankle-to-toe-point distance of a flat foot (m), from the skeleton. */
double foot_toe_reach(void);

/* A neutral standing pose as features (ipm-only mode has no data). */
void foot_neutral_features(double f[FEAT_DIM]);

#endif
