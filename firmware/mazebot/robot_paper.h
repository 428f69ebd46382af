/* Calibration of the paper's robot (one header per robot, chosen in config.h). */
#ifndef MB_ROBOT_PAPER_H
#define MB_ROBOT_PAPER_H

/* HMC5883L gain: register B 0xE0 is the +-8.1 Ga range at 230 counts per gauss, which
 * covers the paper's -800..800 uT (1 Ga = 100 uT). */
#define HMC5883L_GAIN_REGISTER 0xE0
#define HMC5883L_COUNTS_PER_GAUSS 230L
/* The sensor's axes as the robot's: the paper's y axis sees a landmark as a decline.
 * Each is +1 or -1 and which sensor axis (0 x, 1 y, 2 z) feeds it. */
#define MAG_AXIS_X 0
#define MAG_AXIS_Y 1
#define MAG_AXIS_Z 2
#define MAG_SIGN_X 1
#define MAG_SIGN_Y 1
#define MAG_SIGN_Z 1

/* QTR-RC: charge the sensor's capacitor this long (us) before timing its decay. */
#define QTR_CHARGE_US 10

#endif
