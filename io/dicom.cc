// DICOM series: the slice files of one series in a folder, sorted along the slice normal,
// read through DCMTK's dcmdata (uncompressed and RLE transfer syntaxes).
//
// What is read: Part 10 files (the "DICM" preamble), one frame each, one sample per pixel,
// 8 or 16 bits allocated with BitsStored/HighBit low-aligned, signed or not; Image
// Orientation (Patient) the same in every slice, Image Position (Patient) along the slice
// normal at one step (a gap, two slices at one place, or a sheared stack is refused);
// spacing from Pixel Spacing and the positions, never Slice Thickness; Rescale Slope and
// Intercept applied (io/rescale.c, or per slice to float32 when the slices differ). Files
// that are not DICOM are passed over; a folder with more than one series is refused.
#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dctk.h"
#include "dcmtk/dcmdata/dcrledrg.h"
#include "dcmtk/oflog/oflog.h"

#include <dirent.h>
#include <sys/stat.h>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "dicom.h"
#include "vl_error.h"
#include "vl_volume.h"
}

namespace {

struct Slice {
    std::string path;
    std::string series;
    unsigned rows = 0, cols = 0, bits = 0;
    bool is_signed = false;
    double pos[3] = {0, 0, 0};
    double iop[6] = {0, 0, 0, 0, 0, 0};
    double pixel_spacing[2] = {0, 0};   // between rows, between columns
    double slope = 1, intercept = 0;
    double along = 0;                   // position along the slice normal
    std::vector<uint8_t> pixels;        // rows * cols samples, host order
};

struct Failure {
    int code;
    std::string msg;
};

bool has_preamble(const std::string &path)
{
    FILE *f = std::fopen(path.c_str(), "rb");
    if (!f)
        return false;
    char b[132];
    size_t n = std::fread(b, 1, sizeof b, f);
    std::fclose(f);
    return n == sizeof b && std::memcmp(b + 128, "DICM", 4) == 0;
}

int fail(vl_err *err, int code, const std::string &where, const std::string &what)
{
    return vl_fail(err, code, "%s: %s", where.c_str(), what.c_str());
}

bool get_numbers(DcmDataset *ds, const DcmTagKey &tag, double *out, unsigned n)
{
    for (unsigned i = 0; i < n; i++) {
        Float64 v;
        if (ds->findAndGetFloat64(tag, v, i).bad() || !std::isfinite(v))
            return false;
        out[i] = v;
    }
    return true;
}

// Stored values to their low-aligned BitsStored-bit meaning, in host order.
void fix_bits(Slice &s, unsigned stored)
{
    size_t n = (size_t)s.rows * s.cols;
    if (stored >= s.bits)
        return;
    uint32_t mask = (1u << stored) - 1, sign = 1u << (stored - 1);
    for (size_t i = 0; i < n; i++) {
        uint32_t v = s.bits == 8 ? s.pixels[i] : ((uint16_t *)s.pixels.data())[i];
        v &= mask;
        if (s.is_signed && (v & sign))
            v |= ~mask;
        if (s.bits == 8)
            s.pixels[i] = (uint8_t)v;
        else
            ((uint16_t *)s.pixels.data())[i] = (uint16_t)v;
    }
}

int read_pixels(DcmDataset *ds, Slice &s, vl_err *err)
{
    size_t n = (size_t)s.rows * s.cols, bytes = n * (s.bits / 8);
    unsigned long count = 0;
    s.pixels.resize(bytes);
    if (s.bits == 16) {
        const Uint16 *px = nullptr;
        if (ds->findAndGetUint16Array(DCM_PixelData, px, &count).bad() || !px)
            return fail(err, VL_ERR_FORMAT, s.path, "no pixel data");
        if (count < n)
            return fail(err, VL_ERR_FORMAT, s.path, "pixel data shorter than Rows x Columns");
        std::memcpy(s.pixels.data(), px, bytes);
    } else {
        const Uint8 *px = nullptr;
        if (ds->findAndGetUint8Array(DCM_PixelData, px, &count).bad() || !px)
            return fail(err, VL_ERR_FORMAT, s.path, "no pixel data");
        if (count < n)
            return fail(err, VL_ERR_FORMAT, s.path, "pixel data shorter than Rows x Columns");
        std::memcpy(s.pixels.data(), px, bytes);
    }
    return VL_OK;
}

int check_image(DcmDataset *ds, Slice &s, unsigned *stored, vl_err *err)
{
    Uint16 rows = 0, cols = 0, spp = 1, alloc = 0, bits_stored = 0, high = 0, rep = 0;
    Sint32 frames = 1;
    if (ds->findAndGetUint16(DCM_Rows, rows).bad() || ds->findAndGetUint16(DCM_Columns, cols).bad()
        || !rows || !cols)
        return fail(err, VL_ERR_FORMAT, s.path, "no Rows or Columns: not an image");
    if (ds->findAndGetUint16(DCM_SamplesPerPixel, spp).bad())
        spp = 1;
    if (ds->findAndGetSint32(DCM_NumberOfFrames, frames).bad())
        frames = 1; /* absent: one frame */
    ds->findAndGetUint16(DCM_BitsAllocated, alloc);
    ds->findAndGetUint16(DCM_PixelRepresentation, rep);
    if (ds->findAndGetUint16(DCM_BitsStored, bits_stored).bad())
        bits_stored = alloc;
    if (ds->findAndGetUint16(DCM_HighBit, high).bad())
        high = (Uint16)(bits_stored - 1);
    if (spp != 1)
        return fail(err, VL_ERR_UNSUPPORTED, s.path, "Samples per Pixel " + std::to_string(spp) +
                    "; voxlum renders one channel (greyscale)");
    if (frames != 1)
        return fail(err, VL_ERR_UNSUPPORTED, s.path, "multi-frame image (" +
                    std::to_string(frames) + " frames); voxlum reads one slice per file");
    if (alloc != 8 && alloc != 16)
        return fail(err, VL_ERR_UNSUPPORTED, s.path, "Bits Allocated " + std::to_string(alloc) +
                    "; voxlum reads 8 and 16");
    if (!bits_stored || bits_stored > alloc || high != bits_stored - 1)
        return fail(err, VL_ERR_UNSUPPORTED, s.path, "Bits Stored " + std::to_string(bits_stored) +
                    " with High Bit " + std::to_string(high) + " (only low-aligned bits are read)");
    s.rows = rows;
    s.cols = cols;
    s.bits = alloc;
    s.is_signed = rep == 1;
    *stored = bits_stored;
    return VL_OK;
}

int check_frame(DcmDataset *ds, Slice &s, vl_err *err)
{
    if (!get_numbers(ds, DCM_ImagePositionPatient, s.pos, 3))
        return fail(err, VL_ERR_FORMAT, s.path, "no Image Position (Patient): the slice has no "
                    "place in the series");
    if (!get_numbers(ds, DCM_ImageOrientationPatient, s.iop, 6))
        return fail(err, VL_ERR_FORMAT, s.path, "no Image Orientation (Patient)");
    if (!get_numbers(ds, DCM_PixelSpacing, s.pixel_spacing, 2) || !(s.pixel_spacing[0] > 0) ||
        !(s.pixel_spacing[1] > 0))
        return fail(err, VL_ERR_FORMAT, s.path, "no positive Pixel Spacing");
    Float64 v;
    if (ds->findAndGetFloat64(DCM_RescaleSlope, v).good())
        s.slope = v;
    if (ds->findAndGetFloat64(DCM_RescaleIntercept, v).good())
        s.intercept = v;
    if (!std::isfinite(s.slope) || s.slope == 0 || !std::isfinite(s.intercept))
        return fail(err, VL_ERR_FORMAT, s.path, "Rescale Slope must be finite and non-zero");
    return VL_OK;
}

// One slice file: 1 when it was read, 0 when it is not a DICOM image file, negative on error.
int read_slice(const std::string &path, bool wanted, Slice &s, vl_err *err)
{
    if (!has_preamble(path))
        return wanted ? fail(err, VL_ERR_FORMAT, path, "not a DICOM Part 10 file") : 0;
    DcmFileFormat ff;
    OFCondition c = ff.loadFile(path.c_str());
    if (c.bad())
        return fail(err, VL_ERR_FORMAT, path, std::string("DICOM: ") + c.text());
    DcmDataset *ds = ff.getDataset();
    s.path = path;
    DcmXfer xfer(ds->getOriginalXfer());
    if (xfer.isEncapsulated() && ds->chooseRepresentation(EXS_LittleEndianExplicit, nullptr).bad())
        return fail(err, VL_ERR_UNSUPPORTED, path, std::string("transfer syntax ") +
                    xfer.getXferName() + " is compressed; voxlum reads uncompressed and RLE "
                    "(decompress first, e.g. dcmdjpeg)");
    OFString series;
    if (ds->findAndGetOFString(DCM_SeriesInstanceUID, series).bad())
        return fail(err, VL_ERR_FORMAT, path, "no Series Instance UID");
    s.series = series.c_str();
    unsigned stored = 0;
    int rc = check_image(ds, s, &stored, err);
    if (rc >= 0)
        rc = check_frame(ds, s, err);
    if (rc >= 0)
        rc = read_pixels(ds, s, err);
    if (rc < 0)
        return rc;
    fix_bits(s, stored);
    return 1;
}

std::string dir_of(const std::string &path)
{
    size_t slash = path.rfind('/');
    return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

// Every regular file of the folder, in name order (so messages do not depend on readdir).
int list_files(const std::string &dir, std::vector<std::string> &out, vl_err *err)
{
    DIR *d = opendir(dir.c_str());
    if (!d)
        return fail(err, VL_ERR_IO, dir, std::string("cannot open folder: ") + std::strerror(errno));
    while (struct dirent *e = readdir(d)) {
        if (e->d_name[0] == '.')
            continue;
        std::string p = dir + "/" + e->d_name;
        struct stat st;
        if (stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode))
            out.push_back(p);
        if (out.size() > VL_DICOM_MAX_FILES) {
            closedir(d);
            return fail(err, VL_ERR_RANGE, dir, "more than " + std::to_string(VL_DICOM_MAX_FILES) +
                        " files");
        }
    }
    closedir(d);
    std::sort(out.begin(), out.end());
    return VL_OK;
}

std::string fmt(double x)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", x);
    return b;
}

// Same grid, type and orientation in every slice; sorted along the normal at one step.
int check_series(const std::string &name, std::vector<Slice> &sl, double normal[3],
                 double *step, vl_err *err)
{
    const Slice &a = sl[0];
    const double *r = a.iop, *c = a.iop + 3;
    normal[0] = r[1] * c[2] - r[2] * c[1];
    normal[1] = r[2] * c[0] - r[0] * c[2];
    normal[2] = r[0] * c[1] - r[1] * c[0];
    double len = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(len > 0.5))
        return fail(err, VL_ERR_FORMAT, a.path, "Image Orientation (Patient) rows and columns "
                    "are parallel");
    for (int k = 0; k < 3; k++)
        normal[k] /= len;
    for (Slice &s : sl) {
        if (s.rows != a.rows || s.cols != a.cols || s.bits != a.bits || s.is_signed != a.is_signed)
            return fail(err, VL_ERR_FORMAT, s.path, "size or sample type differs from " + a.path);
        for (int i = 0; i < 6; i++)
            if (std::fabs(s.iop[i] - a.iop[i]) > VL_ORIENT_TILT_MAX * 10)
                return fail(err, VL_ERR_FORMAT, s.path, "Image Orientation differs from " + a.path);
        for (int i = 0; i < 2; i++)
            if (std::fabs(s.pixel_spacing[i] - a.pixel_spacing[i]) > 1e-6 * a.pixel_spacing[i])
                return fail(err, VL_ERR_FORMAT, s.path, "Pixel Spacing differs from " + a.path);
        s.along = s.pos[0] * normal[0] + s.pos[1] * normal[1] + s.pos[2] * normal[2];
    }
    std::sort(sl.begin(), sl.end(), [](const Slice &x, const Slice &y) { return x.along < y.along; });
    if (sl.size() == 1) {
        *step = 1; // one slice: its thickness is not a spacing; unit, as NRRD without spacings
        return VL_OK;
    }
    std::vector<double> steps;
    for (size_t i = 1; i < sl.size(); i++)
        steps.push_back(sl[i].along - sl[i - 1].along);
    std::vector<double> sorted = steps;
    std::sort(sorted.begin(), sorted.end());
    double median = sorted[sorted.size() / 2];
    for (size_t i = 0; i < steps.size(); i++) {
        if (steps[i] < 1e-6 * (median > 0 ? median : 1))
            return fail(err, VL_ERR_FORMAT, name, "two slices at one position (" + fmt(sl[i].along) +
                        " mm along the normal): " + sl[i].path + " and " + sl[i + 1].path);
        if (std::fabs(steps[i] - median) > VL_DICOM_STEP_TOLERANCE * median)
            return fail(err, VL_ERR_FORMAT, name, "gap in the series: " + fmt(steps[i]) +
                        " mm between " + sl[i].path + " and " + sl[i + 1].path + ", " +
                        fmt(median) + " mm elsewhere (a slice missing?)");
        // The stack must run along the normal: a shear (gantry tilt) is an oblique grid.
        for (int k = 0; k < 3; k++) {
            double off = sl[i + 1].pos[k] - sl[i].pos[k] - steps[i] * normal[k];
            if (std::fabs(off) > VL_DICOM_STEP_TOLERANCE * median)
                return fail(err, VL_ERR_UNSUPPORTED, name, "slice positions are not along the "
                            "slice normal (gantry tilt): an oblique grid voxlum refuses "
                            "(resample first)");
        }
    }
    double sum = 0;
    for (double s : steps)
        sum += s;
    *step = sum / steps.size();
    return VL_OK;
}

// Same rescale everywhere: keep the stored type and let io/rescale.c map it; else float32.
int assemble(const std::string &name, std::vector<Slice> &sl, vl_raw_volume *out, vl_err *err)
{
    const Slice &a = sl[0];
    out->dims[0] = a.cols;
    out->dims[1] = a.rows;
    out->dims[2] = (uint32_t)sl.size();
    bool same = true;
    for (const Slice &s : sl)
        same = same && s.slope == a.slope && s.intercept == a.intercept;
    vl_sample_type stored = a.bits == 8 ? (a.is_signed ? VL_S8 : VL_U8)
                                        : (a.is_signed ? VL_S16 : VL_U16);
    out->type = same ? stored : VL_F32;
    uint64_t bytes;
    int rc = vl_volume_check_dims(name.c_str(), out->dims, out->type, &bytes, err);
    if (rc < 0)
        return rc;
    out->data = std::malloc((size_t)bytes);
    if (!out->data)
        return fail(err, VL_ERR_NOMEM, name, "out of memory");
    size_t plane = (size_t)a.rows * a.cols;
    vl_raw_volume one = {};
    one.dims[0] = (uint32_t)plane;
    one.dims[1] = one.dims[2] = 1;
    one.type = stored;
    for (size_t z = 0; z < sl.size(); z++) {
        if (same) {
            std::memcpy((uint8_t *)out->data + z * sl[z].pixels.size(), sl[z].pixels.data(),
                        sl[z].pixels.size());
            continue;
        }
        one.data = sl[z].pixels.data();
        float *dst = (float *)out->data + z * plane;
        for (size_t i = 0; i < plane; i++)
            dst[i] = (float)(sl[z].slope * vl_raw_volume_value(&one, i) + sl[z].intercept);
    }
    const uint16_t probe = 1;
    rc = vl_volume_finish(name.c_str(), out, *(const uint8_t *)&probe ? VL_ENDIAN_LITTLE
                                                                    : VL_ENDIAN_BIG, err);
    if (rc >= 0 && same)
        rc = vl_volume_rescale(name.c_str(), out, a.slope, a.intercept, err);
    return rc;
}

// The patient frame: +i along the row direction (column spacing), +j down the columns
// (row spacing), +k along the normal at the series' step; DICOM's patient axes are LPS.
int orient(const std::string &name, const std::vector<Slice> &sl, const double normal[3],
           double step, vl_raw_volume *out, vl_err *err)
{
    const Slice &a = sl[0];
    double axis[3][3];
    for (int k = 0; k < 3; k++) {
        axis[0][k] = a.iop[k] * a.pixel_spacing[1];
        axis[1][k] = a.iop[3 + k] * a.pixel_spacing[0];
        axis[2][k] = normal[k] * step;
    }
    return vl_volume_orient(name.c_str(), out, axis, a.pos, "DICOM Image Orientation (Patient)",
                            err);
}

int load(const std::string &path, vl_raw_volume *out, vl_err *err)
{
    struct stat st;
    if (stat(path.c_str(), &st) != 0)
        return fail(err, VL_ERR_IO, path, std::string("cannot open: ") + std::strerror(errno));
    bool is_dir = S_ISDIR(st.st_mode);
    std::string dir = is_dir ? path : dir_of(path), want;
    std::vector<std::string> files;
    int rc = list_files(dir, files, err);
    if (rc < 0)
        return rc;
    if (!is_dir) {
        Slice first;
        rc = read_slice(path, true, first, err);
        if (rc < 0)
            return rc;
        want = first.series;
    }
    std::vector<Slice> slices;
    std::vector<std::string> series;
    uint64_t voxels = 0;
    for (const std::string &f : files) {
        Slice s;
        rc = read_slice(f, false, s, err);
        if (rc < 0)
            return rc;
        if (rc == 0 || (!want.empty() && s.series != want))
            continue;
        if (std::find(series.begin(), series.end(), s.series) == series.end())
            series.push_back(s.series);
        // Checked as the slices come, so a huge folder fails before it fills the memory.
        voxels += (uint64_t)s.rows * s.cols;
        if (voxels > VL_MAX_VOXELS)
            return fail(err, VL_ERR_RANGE, path, "more than " + std::to_string(VL_MAX_VOXELS) +
                        " voxels in the series");
        slices.push_back(std::move(s));
    }
    if (slices.empty())
        return fail(err, VL_ERR_FORMAT, path, "the directory " + dir + " holds no DICOM image files");
    if (series.size() > 1)
        return fail(err, VL_ERR_FORMAT, path, "mixed series: " + std::to_string(series.size()) +
                    " series in " + dir + " (Series Instance UID " + series[0] + " and " +
                    series[1] + "); give one file to read its series");
    double normal[3], step;
    rc = check_series(path, slices, normal, &step, err);
    if (rc >= 0)
        rc = assemble(path, slices, out, err);
    if (rc >= 0)
        rc = orient(path, slices, normal, step, out, err);
    return rc;
}

} // namespace

extern "C" int vl_dicom_load(const char *path, vl_raw_volume *out, vl_err *err)
{
    std::memset(out, 0, sizeof *out);
    // DCMTK logs its own warnings to stderr; the reader reports in one line instead.
    OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
    DcmRLEDecoderRegistration::registerCodecs();
    int rc;
    try {
        rc = load(path, out, err);
    } catch (const std::bad_alloc &) {
        rc = vl_fail(err, VL_ERR_NOMEM, "%s: out of memory", path);
    }
    if (rc < 0)
        vl_raw_volume_free(out);
    return rc;
}
