/* The controller's parameters as generated from conf/ (firmware/generated/tables.h). */
#include "mb_params.h"

#include "tables.h"

const mb_params_t mb_robot_params = MB_PARAMS_INIT;
