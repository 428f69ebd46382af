/* The robot's controller parameters, defined once in params.c from the generated header. */
#ifndef MB_PARAMS_H
#define MB_PARAMS_H

#include "mb_types.h"

#ifdef __cplusplus
extern "C" {
#endif

extern const mb_params_t mb_robot_params;

#ifdef __cplusplus
}
#endif

#endif
