#include "hmc5883l.h"

#include <Arduino.h>
#include <Wire.h>

#include "config.h"

#define HMC5883L_ADDRESS 0x1E
#define REG_CONFIG_A 0x00
#define REG_CONFIG_B 0x01
#define REG_MODE 0x02
#define REG_DATA 0x03 /* X MSB, X LSB, Z MSB, Z LSB, Y MSB, Y LSB */
#define REG_ID 0x0A
#define OVERFLOW (-4096)

static void write_register(uint8_t reg, uint8_t value)
{
    Wire.beginTransmission(HMC5883L_ADDRESS);
    Wire.write(reg);
    Wire.write(value);
    Wire.endTransmission();
}

uint8_t hmc5883l_begin(void)
{
    uint8_t id[3], i;
    Wire.begin();
    Wire.beginTransmission(HMC5883L_ADDRESS);
    Wire.write(REG_ID);
    if (Wire.endTransmission() != 0 || Wire.requestFrom(HMC5883L_ADDRESS, 3) != 3) {
        return 0;
    }
    for (i = 0; i < 3; i++) {
        id[i] = (uint8_t)Wire.read();
    }
    write_register(REG_CONFIG_A, 0x70); /* 8 samples averaged, 15 Hz, normal measurement */
    write_register(REG_CONFIG_B, HMC5883L_GAIN_REGISTER);
    write_register(REG_MODE, 0x00); /* continuous */
    return id[0] == 'H' && id[1] == '4' && id[2] == '3';
}

/* counts to whole uT (1 Ga = 100 uT), rounded to nearest; an axis in overflow (which
 * carries no sign) keeps its previous reading */
static void to_uT(int16_t counts, int8_t sign, int16_t *uT_out)
{
    int32_t scaled = (int32_t)counts * 100L;
    int32_t half = HMC5883L_COUNTS_PER_GAUSS / 2;
    int32_t uT = (scaled >= 0 ? scaled + half : scaled - half) / HMC5883L_COUNTS_PER_GAUSS;
    if (counts != OVERFLOW) {
        *uT_out = (int16_t)(sign * uT);
    }
}

uint8_t hmc5883l_read(int16_t mag_uT[3])
{
    int16_t axis[3]; /* the sensor's x, y, z */
    uint8_t raw[6], i;
    Wire.beginTransmission(HMC5883L_ADDRESS);
    Wire.write(REG_DATA);
    if (Wire.endTransmission() != 0 || Wire.requestFrom(HMC5883L_ADDRESS, 6) != 6) {
        return 0;
    }
    for (i = 0; i < 6; i++) {
        raw[i] = (uint8_t)Wire.read();
    }
    axis[0] = (int16_t)((raw[0] << 8) | raw[1]);
    axis[2] = (int16_t)((raw[2] << 8) | raw[3]);
    axis[1] = (int16_t)((raw[4] << 8) | raw[5]);
    to_uT(axis[MAG_AXIS_X], MAG_SIGN_X, &mag_uT[0]);
    to_uT(axis[MAG_AXIS_Y], MAG_SIGN_Y, &mag_uT[1]);
    to_uT(axis[MAG_AXIS_Z], MAG_SIGN_Z, &mag_uT[2]);
    return 1;
}
