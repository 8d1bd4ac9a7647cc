// Thin adapter: GDCM's header scanner, pixel decoder and image writer, and
// ITK's NIfTI/NRRD/MetaImage IO on plain buffers.  No own algorithms here
// (see itk_io.h for the contract; the decisions are made in C).
#include "itk_io.h"

#include <cctype>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "gdcmAttribute.h"
#include "gdcmDataElement.h"
#include "gdcmFile.h"
#include "gdcmImage.h"
#include "gdcmImageReader.h"
#include "gdcmImageWriter.h"
#include "gdcmReader.h"
#include "gdcmScanner.h"
#include "gdcmTag.h"
#include "gdcmTrace.h"
#include "gdcmTransferSyntax.h"

#include "itkImage.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImportImageFilter.h"
#include "itkMetaImageIO.h"
#include "itkNiftiImageIO.h"
#include "itkNrrdImageIO.h"

namespace {

// GDCM and ITK print their own warnings to stderr; the callers report
// problems themselves (with the file name), so keep the terminal clean.
void quiet()
{
    gdcm::Trace::DebugOff();
    gdcm::Trace::WarningOff();
    gdcm::Trace::ErrorOff();
    itk::Object::GlobalWarningDisplayOff();
}

void message(char *err, size_t errlen, const std::string &what)
{
    if (err && errlen) {
        std::snprintf(err, errlen, "%s", what.c_str());
    }
}

// The status of the exception being handled, for a catch (...) block: out of
// memory is TT_ADAPTER_NOMEM, anything else -1, with its text (or `unknown`).
int caught(char *err, size_t errlen, const char *unknown)
{
    try {
        throw;
    } catch (const std::bad_alloc &) {
        message(err, errlen, "out of memory");
        return TT_ADAPTER_NOMEM;
    } catch (const itk::MemoryAllocationError &) {
        message(err, errlen, "out of memory");
        return TT_ADAPTER_NOMEM;
    } catch (const std::exception &e) {
        message(err, errlen, e.what());
    } catch (...) {
        message(err, errlen, unknown);
    }
    return -1;
}

// ---- DICOM header scan ------------------------------------------------------

const gdcm::Tag T_TS(0x0002, 0x0010), T_IMAGETYPE(0x0008, 0x0008), T_SOPCLASS(0x0008, 0x0016),
    T_SOPINST(0x0008, 0x0018), T_STUDYDATE(0x0008, 0x0020), T_STUDYTIME(0x0008, 0x0030),
    T_MODALITY(0x0008, 0x0060), T_MANUF(0x0008, 0x0070), T_STUDYDESC(0x0008, 0x1030),
    T_SERIESDESC(0x0008, 0x103e), T_PNAME(0x0010, 0x0010), T_PID(0x0010, 0x0020),
    T_PBIRTH(0x0010, 0x0030), T_PSEX(0x0010, 0x0040), T_THICK(0x0018, 0x0050),
    T_ECHO(0x0018, 0x0086), T_TILT(0x0018, 0x1120), T_STUDYUID(0x0020, 0x000d),
    T_SERIESUID(0x0020, 0x000e), T_STUDYID(0x0020, 0x0010), T_SERIESNUM(0x0020, 0x0011),
    T_ACQNUM(0x0020, 0x0012), T_INSTNUM(0x0020, 0x0013), T_IPP(0x0020, 0x0032),
    T_IOP(0x0020, 0x0037), T_FOR(0x0020, 0x0052), T_SAMPLES(0x0028, 0x0002),
    T_FRAMES(0x0028, 0x0008), T_ROWS(0x0028, 0x0010), T_COLS(0x0028, 0x0011),
    T_SPACING(0x0028, 0x0030), T_BITSALLOC(0x0028, 0x0100), T_PIXREP(0x0028, 0x0103),
    T_INTERCEPT(0x0028, 0x1052), T_SLOPE(0x0028, 0x1053);

// Trim DICOM padding (spaces, NULs) and copy into a fixed buffer.
void copy_value(const char *v, char *dst, size_t cap)
{
    dst[0] = 0;
    if (!v)
        return;
    std::string s(v);
    size_t b = 0, e = s.size();
    while (b < e && (std::isspace((unsigned char)s[b]) || s[b] == '\0'))
        ++b;
    while (e > b && (std::isspace((unsigned char)s[e - 1]) || s[e - 1] == '\0'))
        --e;
    s = s.substr(b, e - b);
    std::snprintf(dst, cap, "%s", s.c_str());
}

// Parse up to n backslash-separated numbers; returns how many were read.
int numbers(const char *v, double *out, int n)
{
    if (!v)
        return 0;
    int k = 0;
    const char *p = v;
    while (k < n && *p) {
        char *end = nullptr;
        double d = std::strtod(p, &end);
        if (end == p)
            break;
        out[k++] = d;
        p = end;
        while (*p == ' ')
            ++p;
        if (*p != '\\')
            break;
        ++p;
    }
    return k;
}

// A DICOM integer as unsigned/long without undefined conversions.
unsigned to_unsigned(const char *v, unsigned fallback)
{
    double d[1];
    if (!numbers(v, d, 1))
        return fallback;
    return d[0] >= 0 && d[0] <= 4294967295.0 ? (unsigned)d[0] : 0u;
}

long to_long(const char *v)
{
    double d[1];
    if (!numbers(v, d, 1))
        return 0;
    return d[0] >= -2147483648.0 && d[0] <= 2147483647.0 ? (long)d[0] : 0;
}

} // namespace

extern "C" int tt_itk_dicom_scan(const char *const *paths, size_t n, tt_itk_dicom_header *out,
                                 char *err, size_t errlen)
{
    quiet();
    try {
        gdcm::Scanner s;
        const gdcm::Tag tags[] = {T_TS,        T_IMAGETYPE, T_SOPCLASS,  T_SOPINST,  T_STUDYDATE,
                                  T_STUDYTIME, T_MODALITY,  T_MANUF,     T_STUDYDESC, T_SERIESDESC,
                                  T_PNAME,     T_PID,       T_PBIRTH,    T_PSEX,     T_THICK,
                                  T_ECHO,      T_TILT,      T_STUDYUID,  T_SERIESUID, T_STUDYID,
                                  T_SERIESNUM, T_ACQNUM,    T_INSTNUM,   T_IPP,      T_IOP,
                                  T_FOR,       T_SAMPLES,   T_FRAMES,    T_ROWS,     T_COLS,
                                  T_SPACING,   T_BITSALLOC, T_PIXREP,    T_INTERCEPT, T_SLOPE};
        for (const gdcm::Tag &t : tags)
            s.AddTag(t);
        std::vector<std::string> files(paths, paths + n);
        if (!s.Scan(files)) {
            message(err, errlen, "GDCM scanner failed");
            return -1;
        }
        for (size_t i = 0; i < n; ++i) {
            tt_itk_dicom_header &h = out[i];
            std::memset(&h, 0, sizeof h);
            const char *f = paths[i];
            if (!s.IsKey(f))
                continue;
            h.parsed = 1;
            copy_value(s.GetValue(f, T_TS), h.transfer_syntax, sizeof h.transfer_syntax);
            copy_value(s.GetValue(f, T_SOPCLASS), h.sop_class_uid, sizeof h.sop_class_uid);
            copy_value(s.GetValue(f, T_SOPINST), h.sop_instance_uid, sizeof h.sop_instance_uid);
            copy_value(s.GetValue(f, T_STUDYUID), h.study_uid, sizeof h.study_uid);
            copy_value(s.GetValue(f, T_SERIESUID), h.series_uid, sizeof h.series_uid);
            copy_value(s.GetValue(f, T_FOR), h.frame_uid, sizeof h.frame_uid);
            copy_value(s.GetValue(f, T_MODALITY), h.modality, sizeof h.modality);
            copy_value(s.GetValue(f, T_IMAGETYPE), h.image_type, sizeof h.image_type);
            copy_value(s.GetValue(f, T_PNAME), h.patient_name, sizeof h.patient_name);
            copy_value(s.GetValue(f, T_PID), h.patient_id, sizeof h.patient_id);
            copy_value(s.GetValue(f, T_PBIRTH), h.patient_birth_date, sizeof h.patient_birth_date);
            copy_value(s.GetValue(f, T_PSEX), h.patient_sex, sizeof h.patient_sex);
            copy_value(s.GetValue(f, T_STUDYDATE), h.study_date, sizeof h.study_date);
            copy_value(s.GetValue(f, T_STUDYTIME), h.study_time, sizeof h.study_time);
            copy_value(s.GetValue(f, T_STUDYDESC), h.study_description, sizeof h.study_description);
            copy_value(s.GetValue(f, T_STUDYID), h.study_id, sizeof h.study_id);
            copy_value(s.GetValue(f, T_SERIESDESC), h.series_description,
                       sizeof h.series_description);
            copy_value(s.GetValue(f, T_SERIESNUM), h.series_number, sizeof h.series_number);
            copy_value(s.GetValue(f, T_MANUF), h.manufacturer, sizeof h.manufacturer);
            h.has_ipp = numbers(s.GetValue(f, T_IPP), h.ipp, 3) == 3;
            h.has_iop = numbers(s.GetValue(f, T_IOP), h.iop, 6) == 6;
            h.has_spacing = numbers(s.GetValue(f, T_SPACING), h.pixel_spacing, 2) == 2;
            double v[1];
            h.slope = numbers(s.GetValue(f, T_SLOPE), v, 1) ? v[0] : 1.0;
            h.has_rescale = numbers(s.GetValue(f, T_INTERCEPT), v, 1) == 1;
            h.intercept = h.has_rescale ? v[0] : 0.0;
            h.gantry_tilt = numbers(s.GetValue(f, T_TILT), v, 1) ? v[0] : 0.0;
            h.slice_thickness = numbers(s.GetValue(f, T_THICK), v, 1) ? v[0] : 0.0;
            h.rows = to_unsigned(s.GetValue(f, T_ROWS), 0);
            h.cols = to_unsigned(s.GetValue(f, T_COLS), 0);
            h.frames = to_unsigned(s.GetValue(f, T_FRAMES), 1);
            h.samples = to_unsigned(s.GetValue(f, T_SAMPLES), 1);
            h.bits_allocated = to_unsigned(s.GetValue(f, T_BITSALLOC), 0);
            h.pixel_representation = to_unsigned(s.GetValue(f, T_PIXREP), 0);
            h.instance_number = to_long(s.GetValue(f, T_INSTNUM));
            h.acquisition_number = to_long(s.GetValue(f, T_ACQNUM));
            h.echo_number = to_long(s.GetValue(f, T_ECHO));
        }
        return 0;
    } catch (...) {
        return caught(err, errlen, "unknown GDCM error");
    }
}

namespace {

template <typename T>
void convert(const char *buf, size_t n, unsigned stored, bool is_signed, float *out)
{
    const T *p = reinterpret_cast<const T *>(buf);
    const unsigned bits = 8 * sizeof(T);
    for (size_t i = 0; i < n; ++i) {
        long long v = (long long)p[i];
        if (stored > 0 && stored < bits) {
            unsigned long long u = (unsigned long long)p[i] & ((1ull << stored) - 1ull);
            v = (long long)u;
            if (is_signed && (u >> (stored - 1)) & 1ull)
                v -= (long long)(1ull << stored);
        }
        out[i] = (float)v;
    }
}

} // namespace

extern "C" int tt_itk_dicom_read_pixels(const char *path, unsigned cols, unsigned rows, float *out,
                                        char *err, size_t errlen)
{
    quiet();
    try {
        // Where the pixel data's value starts (its value skipped), to tell a
        // truncated file: GDCM itself reads one and pads it silently.
        size_t value_start = 0, file_size = 0;
        {
            gdcm::Reader pre;
            pre.SetFileName(path);
            std::set<gdcm::Tag> skip;
            skip.insert(gdcm::Tag(0x7fe0, 0x0010));
            if (pre.ReadUpToTag(gdcm::Tag(0x7fe0, 0x0010), skip))
                value_start = pre.GetStreamCurrentPosition();
            std::ifstream in(path, std::ios::binary | std::ios::ate);
            if (in)
                file_size = (size_t)in.tellg();
        }
        gdcm::ImageReader r;
        r.SetFileName(path);
        if (!r.Read()) {
            message(err, errlen, "GDCM cannot read the image (truncated or not an image)");
            return -1;
        }
        const gdcm::Image &im = r.GetImage();
        const unsigned *d = im.GetDimensions();
        unsigned nd = im.GetNumberOfDimensions();
        if (d[0] != cols || d[1] != rows || (nd > 2 && d[2] != 1)) {
            message(err, errlen, "pixel data is " + std::to_string(d[0]) + " x " +
                                     std::to_string(d[1]) + " x " +
                                     std::to_string(nd > 2 ? d[2] : 1) + ", the header says " +
                                     std::to_string(cols) + " x " + std::to_string(rows));
            return -1;
        }
        const gdcm::PixelFormat &pf = im.GetPixelFormat();
        if (pf.GetSamplesPerPixel() != 1) {
            message(err, errlen, "colour images (samples per pixel " +
                                     std::to_string(pf.GetSamplesPerPixel()) + ") are not CT");
            return -1;
        }
        // GDCM's raw decoder masks unused high bits only for 16-bit pixels and
        // asserts on any other width with BitsStored != BitsAllocated
        // (ImageCodec::DoOverlayCleanup): refuse those before decoding.
        unsigned alloc = pf.GetBitsAllocated(), bits = pf.GetBitsStored();
        if ((alloc != 8 && alloc != 16 && alloc != 32) || bits == 0 || bits > alloc ||
            (alloc > 8 && alloc != 16 && bits != alloc)) {
            message(err, errlen, "unsupported pixel format: Bits Allocated " +
                                     std::to_string(alloc) + ", Bits Stored " +
                                     std::to_string(bits));
            return -1;
        }
        const gdcm::DataElement &px = im.GetDataElement();
        if (px.IsEmpty()) {
            message(err, errlen, "no pixel data");
            return -1;
        }
        size_t len = im.GetBufferLength();
        size_t n = (size_t)cols * rows;
        std::vector<char> buf(len);
        if (!im.GetBuffer(buf.data())) {
            message(err, errlen, "GDCM cannot decode the pixel data (truncated or unsupported "
                                 "compression)");
            return -1;
        }
        // An uncompressed pixel data element must hold all pixels.
        const gdcm::ByteValue *bv = px.GetByteValue();
        if (bv && !im.GetTransferSyntax().IsEncapsulated()) {
            size_t declared = bv->GetLength();
            if (declared < len || (value_start && file_size && value_start + declared > file_size)) {
                size_t have = file_size > value_start ? file_size - value_start : 0;
                message(err, errlen, "truncated pixel data: the file holds " +
                                         std::to_string(have < declared ? have : declared) +
                                         " of " + std::to_string(len) + " bytes");
                return -1;
            }
        }
        unsigned stored = pf.GetBitsStored();
        bool sgn = pf.GetPixelRepresentation() == 1;
        switch (pf.GetScalarType()) {
        case gdcm::PixelFormat::UINT8:
            convert<uint8_t>(buf.data(), n, stored, sgn, out);
            break;
        case gdcm::PixelFormat::INT8:
            convert<int8_t>(buf.data(), n, stored, sgn, out);
            break;
        case gdcm::PixelFormat::UINT16:
            convert<uint16_t>(buf.data(), n, stored, sgn, out);
            break;
        case gdcm::PixelFormat::INT16:
            convert<int16_t>(buf.data(), n, stored, sgn, out);
            break;
        case gdcm::PixelFormat::UINT32:
            convert<uint32_t>(buf.data(), n, stored, sgn, out);
            break;
        case gdcm::PixelFormat::INT32:
            convert<int32_t>(buf.data(), n, stored, sgn, out);
            break;
        case gdcm::PixelFormat::FLOAT32: {
            const float *p = reinterpret_cast<const float *>(buf.data());
            for (size_t i = 0; i < n; ++i)
                out[i] = p[i];
            break;
        }
        case gdcm::PixelFormat::FLOAT64: {
            const double *p = reinterpret_cast<const double *>(buf.data());
            for (size_t i = 0; i < n; ++i)
                out[i] = (float)p[i];
            break;
        }
        default:
            message(err, errlen, std::string("unsupported pixel format ") + pf.GetScalarTypeAsString());
            return -1;
        }
        if (len < n * pf.GetPixelSize()) {
            message(err, errlen, "pixel data holds fewer pixels than the header says");
            return -1;
        }
        return 0;
    } catch (...) {
        return caught(err, errlen, "unknown GDCM error");
    }
}

namespace {

void put(gdcm::DataSet &ds, const gdcm::Tag &t, gdcm::VR vr, const char *value)
{
    std::string v = value ? value : "";
    if (v.size() % 2)
        v.push_back(vr == gdcm::VR::UI ? '\0' : ' ');
    gdcm::DataElement de(t);
    de.SetVR(vr);
    de.SetByteValue(v.data(), (uint32_t)v.size());
    ds.Replace(de);
}

// A DS value of at most 16 characters.
std::string ds_value(double x)
{
    char b[32];
    for (int prec = 12; prec > 1; --prec) {
        std::snprintf(b, sizeof b, "%.*g", prec, x);
        if (std::strlen(b) <= 16)
            break;
    }
    return b;
}

} // namespace

extern "C" int tt_itk_dicom_write_slice(const char *path, const tt_itk_dicom_slice *s, char *err,
                                        size_t errlen)
{
    quiet();
    try {
        gdcm::ImageWriter w;
        gdcm::Image &im = w.GetImage();
        im.SetNumberOfDimensions(2);
        im.SetDimension(0, s->cols);
        im.SetDimension(1, s->rows);
        im.SetPixelFormat(gdcm::PixelFormat(gdcm::PixelFormat::INT16));
        im.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
        im.SetOrigin(s->ipp);
        im.SetOrigin(2, s->ipp[2]); // a 2-D image keeps only two otherwise
        im.SetDirectionCosines(s->iop);
        im.SetSpacing(0, s->pixel_spacing[1]); // x: between columns
        im.SetSpacing(1, s->pixel_spacing[0]); // y: between rows
        im.SetIntercept(s->intercept);
        im.SetSlope(s->slope);
        gdcm::DataElement pd(gdcm::Tag(0x7fe0, 0x0010));
        pd.SetVR(gdcm::VR::OW);
        pd.SetByteValue(reinterpret_cast<const char *>(s->pixels),
                        (uint32_t)((size_t)s->cols * s->rows * sizeof(int16_t)));
        im.SetDataElement(pd);
        im.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);

        gdcm::File &f = w.GetFile();
        f.GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
        gdcm::DataSet &ds = f.GetDataSet();
        put(ds, gdcm::Tag(0x0008, 0x0005), gdcm::VR::CS, "ISO_IR 100");
        put(ds, gdcm::Tag(0x0028, 0x0004), gdcm::VR::CS, "MONOCHROME2");
        put(ds, T_IMAGETYPE, gdcm::VR::CS, "DERIVED\\SECONDARY\\AXIAL");
        put(ds, T_SOPCLASS, gdcm::VR::UI, s->sop_class_uid);
        put(ds, T_SOPINST, gdcm::VR::UI, s->sop_instance_uid);
        put(ds, T_STUDYDATE, gdcm::VR::DA, s->study_date);
        put(ds, gdcm::Tag(0x0008, 0x0023), gdcm::VR::DA, s->study_date); // content date
        put(ds, T_STUDYTIME, gdcm::VR::TM, s->study_time);
        put(ds, gdcm::Tag(0x0008, 0x0033), gdcm::VR::TM, s->study_time); // content time
        put(ds, gdcm::Tag(0x0008, 0x0050), gdcm::VR::SH, "");             // accession
        put(ds, T_MODALITY, gdcm::VR::CS, s->modality);
        put(ds, T_MANUF, gdcm::VR::LO, s->manufacturer);
        put(ds, gdcm::Tag(0x0008, 0x0090), gdcm::VR::PN, ""); // referring physician
        put(ds, T_SERIESDESC, gdcm::VR::LO, s->series_description);
        put(ds, T_PNAME, gdcm::VR::PN, s->patient_name);
        put(ds, T_PID, gdcm::VR::LO, s->patient_id);
        put(ds, T_PBIRTH, gdcm::VR::DA, "");
        put(ds, T_PSEX, gdcm::VR::CS, "O");
        put(ds, T_THICK, gdcm::VR::DS, ds_value(s->slice_thickness).c_str());
        put(ds, gdcm::Tag(0x0018, 0x0060), gdcm::VR::DS, "120"); // KVP
        put(ds, gdcm::Tag(0x0018, 0x5100), gdcm::VR::CS, "HFS"); // patient position
        put(ds, gdcm::Tag(0x0020, 0x0060), gdcm::VR::CS, "");    // laterality
        put(ds, gdcm::Tag(0x0028, 0x1054), gdcm::VR::LO, "HU");  // rescale type
        put(ds, T_STUDYUID, gdcm::VR::UI, s->study_uid);
        put(ds, T_SERIESUID, gdcm::VR::UI, s->series_uid);
        put(ds, T_STUDYID, gdcm::VR::SH, s->study_id);
        put(ds, T_SERIESNUM, gdcm::VR::IS, s->series_number);
        put(ds, T_ACQNUM, gdcm::VR::IS, "1");
        put(ds, T_INSTNUM, gdcm::VR::IS, std::to_string(s->instance_number).c_str());
        put(ds, T_FOR, gdcm::VR::UI, s->frame_uid);
        put(ds, gdcm::Tag(0x0020, 0x1040), gdcm::VR::LO, ""); // position reference indicator
        put(ds, gdcm::Tag(0x0020, 0x1041), gdcm::VR::DS, ds_value(s->slice_location).c_str());
        w.SetFileName(path);
        if (!w.Write()) {
            message(err, errlen, "GDCM could not write the file");
            return -1;
        }
        return 0;
    } catch (...) {
        return caught(err, errlen, "unknown GDCM error");
    }
}

// ---- NIfTI / NRRD / MetaImage through ITK ------------------------------------

namespace {

using FloatImage = itk::Image<float, 3>;

bool ends_with(const std::string &s, const char *suffix)
{
    size_t n = std::strlen(suffix);
    if (s.size() < n)
        return false;
    for (size_t i = 0; i < n; ++i)
        if (std::tolower((unsigned char)s[s.size() - n + i]) != suffix[i])
            return false;
    return true;
}

// The ImageIO for a file name (by extension; no factory registration needed).
itk::ImageIOBase::Pointer io_for(const std::string &path)
{
    if (ends_with(path, ".nii") || ends_with(path, ".nii.gz") || ends_with(path, ".hdr") ||
        ends_with(path, ".img") || ends_with(path, ".img.gz"))
        return itk::NiftiImageIO::New().GetPointer();
    if (ends_with(path, ".nrrd") || ends_with(path, ".nhdr"))
        return itk::NrrdImageIO::New().GetPointer();
    if (ends_with(path, ".mha") || ends_with(path, ".mhd"))
        return itk::MetaImageIO::New().GetPointer();
    return nullptr;
}

} // namespace

extern "C" int tt_itk_image_info(const char *path, size_t dim[3], double origin[3],
                                 double spacing[3], double direction[9], unsigned *components,
                                 uint64_t *data_bytes, char *err, size_t errlen)
{
    quiet();
    try {
        itk::ImageIOBase::Pointer io = io_for(path);
        if (!io) {
            message(err, errlen, "unknown volume format (expected .nii, .nii.gz, .nrrd, .nhdr, "
                                 ".mha or .mhd)");
            return -1;
        }
        io->SetFileName(path);
        io->ReadImageInformation();
        unsigned nd = io->GetNumberOfDimensions();
        if (nd < 2) {
            message(err, errlen, "a volume needs 2 or 3 dimensions, the file has " +
                                     std::to_string(nd));
            return -1;
        }
        for (unsigned a = 3; a < nd; ++a)
            if (io->GetDimensions(a) > 1) {
                message(err, errlen, "a " + std::to_string(nd) +
                                         "-D image (time series?) is not a single volume");
                return -1;
            }
        for (unsigned a = 0; a < 3; ++a) {
            dim[a] = a < nd ? io->GetDimensions(a) : 1;
            origin[a] = a < nd ? io->GetOrigin(a) : 0.0;
            spacing[a] = a < nd ? io->GetSpacing(a) : 1.0;
        }
        for (unsigned c = 0; c < 3; ++c)
            for (unsigned r = 0; r < 3; ++r) {
                double v = (r == c) ? 1.0 : 0.0;
                if (c < nd && r < nd)
                    v = io->GetDirection(c)[r];
                direction[3 * r + c] = v;
            }
        *components = io->GetNumberOfComponents();
        *data_bytes = (uint64_t)io->GetImageSizeInBytes();
        return 0;
    } catch (...) {
        return caught(err, errlen, "unknown ITK error");
    }
}

extern "C" int tt_itk_image_read(const char *path, const size_t dim[3], float *out, char *err,
                                 size_t errlen)
{
    quiet();
    try {
        using Reader = itk::ImageFileReader<FloatImage>;
        Reader::Pointer r = Reader::New();
        r->SetImageIO(io_for(path));
        r->SetFileName(path);
        r->Update();
        FloatImage *img = r->GetOutput();
        FloatImage::SizeType sz = img->GetLargestPossibleRegion().GetSize();
        if (sz[0] != dim[0] || sz[1] != dim[1] || sz[2] != dim[2]) {
            message(err, errlen, "the voxels read do not match the header's dimensions");
            return -1;
        }
        std::memcpy(out, img->GetBufferPointer(), dim[0] * dim[1] * dim[2] * sizeof(float));
        return 0;
    } catch (...) {
        return caught(err, errlen, "unknown ITK error");
    }
}

namespace {
// One writer for float volumes and uint8 label maps.
template <typename T>
int write_image(const char *path, const T *data, const size_t dim[3], const double origin[3],
                const double spacing[3], const double direction[9], char *err, size_t errlen)
{
    quiet();
    try {
        itk::ImageIOBase::Pointer io = io_for(path);
        if (!io) {
            message(err, errlen, "unknown volume format (expected .nii, .nii.gz, .nrrd or .mha)");
            return -1;
        }
        using Import = itk::ImportImageFilter<T, 3>;
        typename Import::Pointer imp = Import::New();
        typename Import::SizeType size;
        typename Import::IndexType start;
        double org[3], sp[3];
        typename Import::DirectionType dir;
        for (int a = 0; a < 3; ++a) {
            size[a] = dim[a];
            start[a] = 0;
            org[a] = origin[a];
            sp[a] = spacing[a];
            for (int c = 0; c < 3; ++c)
                dir(a, c) = direction[3 * a + c];
        }
        typename Import::RegionType region;
        region.SetIndex(start);
        region.SetSize(size);
        imp->SetRegion(region);
        imp->SetOrigin(org);
        imp->SetSpacing(sp);
        imp->SetDirection(dir);
        imp->SetImportPointer(const_cast<T *>(data), dim[0] * dim[1] * dim[2], false);
        using Writer = itk::ImageFileWriter<itk::Image<T, 3>>;
        typename Writer::Pointer w = Writer::New();
        w->SetImageIO(io);
        w->SetFileName(path);
        w->SetInput(imp->GetOutput());
        w->SetUseCompression(true);
        w->Update();
        return 0;
    } catch (...) {
        return caught(err, errlen, "unknown ITK error");
    }
}
} // namespace

extern "C" int tt_itk_image_write(const char *path, const float *data, const size_t dim[3],
                                  const double origin[3], const double spacing[3],
                                  const double direction[9], char *err, size_t errlen)
{
    return write_image<float>(path, data, dim, origin, spacing, direction, err, errlen);
}

extern "C" int tt_itk_label_write(const char *path, const uint8_t *data, const size_t dim[3],
                                  const double origin[3], const double spacing[3],
                                  const double direction[9], char *err, size_t errlen)
{
    return write_image<uint8_t>(path, data, dim, origin, spacing, direction, err, errlen);
}
