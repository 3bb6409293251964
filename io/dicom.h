/* DICOM series through DCMTK (io/dicom.cc, C++ with a C interface; desktop builds only).
 * The entry point, vl_dicom_load, is declared in vl_volume.h with the other readers. */
#ifndef VL_DICOM_H
#define VL_DICOM_H

/* Largest number of slice files one series may have (a folder scanned for them). */
#define VL_DICOM_MAX_FILES 16384

/* Two neighbouring slices may be this much (relative) further apart or closer than the
 * series' median step before the series counts as having a gap: positions are written
 * with a few decimals, so rounding moves them by micrometres, while one missing slice
 * doubles a step. */
#define VL_DICOM_STEP_TOLERANCE 0.02

#endif
