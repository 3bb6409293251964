/* `voxlum info --plan`: the stages of a scene's frames and their measured costs. */
#ifndef VL_INFO_PLAN_H
#define VL_INFO_PLAN_H

int vl_info_plan(int argc, char **argv);

#endif
