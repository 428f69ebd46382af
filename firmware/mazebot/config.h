/* Which robot this build is for: its calibration header. The link's rate is the generated
 * header's MB_LINK_BAUD (backend.baudrate, the HC-05's factory data-mode rate 9600). */
#ifndef MB_CONFIG_H
#define MB_CONFIG_H

#include "robot_paper.h"

#endif
