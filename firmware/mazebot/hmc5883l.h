/* The HMC5883L three-axis magnetometer on I2C (Wire, address 0x1E), in continuous mode
 * at 15 Hz with 8-sample averaging. Readings in whole uT in the robot's axes (robot_*.h);
 * an axis in overflow keeps its previous reading. */
#ifndef MB_HMC5883L_H
#define MB_HMC5883L_H

#include <stdint.h>

/* 1 when the chip answered with its identification "H43". */
uint8_t hmc5883l_begin(void);
/* 1 when six bytes came; ``mag_uT`` is left as it was otherwise. */
uint8_t hmc5883l_read(int16_t mag_uT[3]);

#endif
