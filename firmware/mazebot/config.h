/* Which robot this build is for: its calibration header. */
#ifndef MB_CONFIG_H
#define MB_CONFIG_H

#include "robot_paper.h"

#define MB_LINK_BAUD 9600L /* the HC-05's factory data-mode rate */

#endif
