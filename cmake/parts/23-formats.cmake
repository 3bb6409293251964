# NIfTI (nifti_clib), MetaImage and DICOM series (DCMTK, C++, desktop only) next to NRRD:
# io/nifti.c, io/metaimage.c, io/dicom.cc, io/orient.c, `voxlum convert`, tests/formats.
if(VL_CORE_ONLY)
  return()
endif()

# nifti_clib: Debian's libnifti2-dev (also built for armhf and arm64), NIfTI-1 and -2.
find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
find_library(ZNZ_LIBRARY znz REQUIRED)
target_include_directories(voxlum_io PRIVATE ${NIFTI_INCLUDE_DIR})
target_link_libraries(voxlum_io PUBLIC ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY} ZLIB::ZLIB m)
