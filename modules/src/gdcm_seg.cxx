// Thin adapter: DICOM Surface Segmentation and the labelmap (binary)
// Segmentation through GDCM 3.0 (see gdcm_seg.h).
// Only GDCM calls and data-set plumbing live here; every value comes ready
// from surface_seg.c.
#include "gdcm_seg.h"

#include <new>

#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmFileMetaInformation.h>
#include <gdcmItem.h>
#include <gdcmMeshPrimitive.h>
#include <gdcmReader.h>
#include <gdcmSegment.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmSurface.h>
#include <gdcmSurfaceHelper.h>
#include <gdcmSurfaceWriter.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>
#include <gdcmWriter.h>

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

namespace {

void fail(char *err, size_t errlen, const std::string &msg)
{
    if (err && errlen)
        std::snprintf(err, errlen, "%s", msg.c_str());
}

// A string element, padded to even length (UI with NUL, text with space).
void put(gdcm::DataSet &ds, uint16_t group, uint16_t element, gdcm::VR vr, const char *value)
{
    std::string v = value ? value : "";
    if (v.size() % 2)
        v.push_back(vr == gdcm::VR::UI ? '\0' : ' ');
    gdcm::DataElement de(gdcm::Tag(group, element));
    de.SetVR(vr);
    de.SetByteValue(v.data(), (uint32_t)v.size());
    ds.Replace(de);
}

gdcm::SmartPointer<gdcm::SequenceOfItems> new_sequence(gdcm::DataSet &ds, uint16_t group,
                                                       uint16_t element)
{
    gdcm::SmartPointer<gdcm::SequenceOfItems> sq = new gdcm::SequenceOfItems;
    sq->SetLengthToUndefined();
    gdcm::DataElement de(gdcm::Tag(group, element));
    de.SetVR(gdcm::VR::SQ);
    de.SetValue(*sq);
    de.SetVLToUndefined();
    ds.Replace(de);
    return sq;
}

gdcm::Item new_item()
{
    gdcm::Item item;
    item.SetVLToUndefined();
    return item;
}

const char *uid_at(const tt_gdcm_seg_input *in, size_t i)
{
    return in->source_instance_uids + TT_GDCM_UID * i;
}

// The Image SOP Instance Reference items of the source series.
void put_instances(gdcm::SequenceOfItems &sq, const tt_gdcm_seg_input *in)
{
    for (size_t i = 0; i < in->source_instance_count; i++) {
        gdcm::Item item = new_item();
        put(item.GetNestedDataSet(), 0x0008, 0x1150, gdcm::VR::UI, in->source_sop_class_uid);
        put(item.GetNestedDataSet(), 0x0008, 0x1155, gdcm::VR::UI, uid_at(in, i));
        sq.AddItem(item);
    }
}

// The identity every segmentation object carries: SOP Common, Patient,
// General Study, General and Segmentation Series, Frame of Reference,
// General and Enhanced General Equipment.
void put_identity(gdcm::DataSet &ds, const tt_gdcm_seg_input *in, const char *sop_class)
{
    // SOP Common
    put(ds, 0x0008, 0x0016, gdcm::VR::UI, sop_class);
    put(ds, 0x0008, 0x0018, gdcm::VR::UI, in->sop_instance_uid);
    if (in->charset && *in->charset)
        put(ds, 0x0008, 0x0005, gdcm::VR::CS, in->charset);
    put(ds, 0x0008, 0x0012, gdcm::VR::DA, in->content_date);
    put(ds, 0x0008, 0x0013, gdcm::VR::TM, in->content_time);
    put(ds, 0x0008, 0x0201, gdcm::VR::SH, "+0000");
    // Patient
    put(ds, 0x0010, 0x0010, gdcm::VR::PN, in->patient_name);
    put(ds, 0x0010, 0x0020, gdcm::VR::LO, in->patient_id);
    put(ds, 0x0010, 0x0030, gdcm::VR::DA, in->patient_birth_date);
    put(ds, 0x0010, 0x0040, gdcm::VR::CS, in->patient_sex);
    // General Study
    put(ds, 0x0020, 0x000D, gdcm::VR::UI, in->study_uid);
    put(ds, 0x0008, 0x0020, gdcm::VR::DA, in->study_date);
    put(ds, 0x0008, 0x0030, gdcm::VR::TM, in->study_time);
    put(ds, 0x0008, 0x0090, gdcm::VR::PN, "");
    put(ds, 0x0020, 0x0010, gdcm::VR::SH, in->study_id);
    put(ds, 0x0008, 0x0050, gdcm::VR::SH, "");
    if (in->study_description && *in->study_description)
        put(ds, 0x0008, 0x1030, gdcm::VR::LO, in->study_description);
    // General Series, Segmentation Series
    put(ds, 0x0008, 0x0060, gdcm::VR::CS, "SEG");
    put(ds, 0x0020, 0x000E, gdcm::VR::UI, in->series_uid);
    put(ds, 0x0020, 0x0011, gdcm::VR::IS, std::to_string(in->series_number).c_str());
    put(ds, 0x0008, 0x103E, gdcm::VR::LO, in->series_description);
    put(ds, 0x0008, 0x0021, gdcm::VR::DA, in->content_date);
    put(ds, 0x0008, 0x0031, gdcm::VR::TM, in->content_time);
    // Frame of Reference
    put(ds, 0x0020, 0x0052, gdcm::VR::UI, in->frame_of_reference_uid);
    put(ds, 0x0020, 0x1040, gdcm::VR::LO, "");
    // General and Enhanced General Equipment
    put(ds, 0x0008, 0x0070, gdcm::VR::LO, in->manufacturer);
    put(ds, 0x0008, 0x1090, gdcm::VR::LO, in->model_name);
    put(ds, 0x0018, 0x1000, gdcm::VR::LO, in->device_serial);
    put(ds, 0x0018, 0x1020, gdcm::VR::LO, in->software_version);
}

// Common Instance Reference: the source series and its instances.
void put_common_instance_reference(gdcm::DataSet &ds, const tt_gdcm_seg_input *in)
{
    if (in->source_instance_count > 0) {
        gdcm::SmartPointer<gdcm::SequenceOfItems> rs = new_sequence(ds, 0x0008, 0x1115);
        gdcm::Item series = new_item();
        put(series.GetNestedDataSet(), 0x0020, 0x000E, gdcm::VR::UI, in->source_series_uid);
        gdcm::SmartPointer<gdcm::SequenceOfItems> ri =
            new_sequence(series.GetNestedDataSet(), 0x0008, 0x114A);
        put_instances(*ri, in);
        rs->AddItem(series);
    }
}

int write_impl(const tt_gdcm_seg_input *in, const char *path, char *err, size_t errlen)
{
    const uint64_t point_bytes = (uint64_t)in->point_count * 3 * sizeof(float);
    const uint64_t index_bytes = (uint64_t)in->triangle_count * 3 * sizeof(uint32_t);
    if (point_bytes > 0xFFFFFFF0u || index_bytes > 0xFFFFFFF0u) {
        fail(err, errlen, "surface too large for one DICOM element (4 GiB)");
        return -1;
    }
    // our own stream: GDCM asserts (aborts) on a file it cannot open
    std::ofstream os(path, std::ios::out | std::ios::binary | std::ios::trunc);
    if (!os) {
        fail(err, errlen, std::string("cannot create: ") + std::strerror(errno));
        return -1;
    }
    gdcm::SurfaceWriter w; // 3.0.21 writes triangles as (0066,0041) OL itself
    w.SetStream(os);
    gdcm::File &file = w.GetFile();
    file.GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
    gdcm::DataSet &ds = file.GetDataSet();

    put_identity(ds, in, "1.2.840.10008.5.1.4.1.1.66.5");
    // Surface Segmentation: Content Identification
    put(ds, 0x0020, 0x0013, gdcm::VR::IS, "1");
    put(ds, 0x0070, 0x0080, gdcm::VR::CS, in->content_label);
    put(ds, 0x0070, 0x0081, gdcm::VR::LO, in->description ? in->description : "");
    put(ds, 0x0070, 0x0084, gdcm::VR::PN, "");
    put(ds, 0x0008, 0x0023, gdcm::VR::DA, in->content_date);
    put(ds, 0x0008, 0x0033, gdcm::VR::TM, in->content_time);
    put_common_instance_reference(ds, in);

    // The Segment Sequence item GDCM fills in, with the Type 2 sequences it
    // omits created first (it reuses existing items and elements).
    {
        gdcm::SmartPointer<gdcm::SequenceOfItems> segs = new_sequence(ds, 0x0062, 0x0002);
        gdcm::Item seg = new_item();
        gdcm::SmartPointer<gdcm::SequenceOfItems> refs =
            new_sequence(seg.GetNestedDataSet(), 0x0066, 0x002B);
        gdcm::Item ref = new_item();
        gdcm::SmartPointer<gdcm::SequenceOfItems> src =
            new_sequence(ref.GetNestedDataSet(), 0x0066, 0x002E);
        put_instances(*src, in);
        refs->AddItem(ref);
        if (in->description && *in->description)
            put(seg.GetNestedDataSet(), 0x0062, 0x0006, gdcm::VR::ST, in->description);
        segs->AddItem(seg);

        gdcm::SmartPointer<gdcm::SequenceOfItems> surfs = new_sequence(ds, 0x0066, 0x0002);
        gdcm::Item surf = new_item();
        new_sequence(surf.GetNestedDataSet(), 0x0066, 0x0012); // Surface Points Normals
        surfs->AddItem(surf);
    }

    gdcm::SmartPointer<gdcm::Segment> segment = new gdcm::Segment;
    segment->SetSegmentNumber(1);
    segment->SetSegmentLabel(in->label);
    segment->SetSegmentAlgorithmType(gdcm::Segment::AUTOMATIC);
    segment->SetPropertyCategory(
        gdcm::SegmentHelper::BasicCodedEntry("91723000", "SCT", "Anatomical Structure"));
    segment->SetPropertyType(
        gdcm::SegmentHelper::BasicCodedEntry(in->type_code, in->type_scheme, in->type_meaning));

    gdcm::SmartPointer<gdcm::Surface> surface = new gdcm::Surface;
    surface->SetSurfaceNumber(1);
    surface->SetSurfaceProcessing(false);
    std::vector<float> rgb = {in->color[0] / 255.f, in->color[1] / 255.f, in->color[2] / 255.f};
    surface->SetRecommendedDisplayGrayscaleValue(
        gdcm::SurfaceHelper::RGBToRecommendedDisplayGrayscale(rgb, 1.f));
    surface->SetRecommendedDisplayCIELabValue(
        gdcm::SurfaceHelper::RGBToRecommendedDisplayCIELab(rgb, 1.f));
    surface->SetRecommendedPresentationOpacity((float)in->opacity);
    surface->SetRecommendedPresentationType(gdcm::Surface::SURFACE);
    auto state = [](int v) {
        return v > 0 ? gdcm::Surface::YES : v == 0 ? gdcm::Surface::NO : gdcm::Surface::UNKNOWN;
    };
    surface->SetFiniteVolume(state(in->finite_volume));
    surface->SetManifold(state(in->manifold));
    surface->SetAlgorithmFamily(gdcm::SegmentHelper::BasicCodedEntry(
        "123106", "DCM", "Multi-Scale/Resolution Filtering"));
    surface->SetAlgorithmName(in->algorithm_name);
    surface->SetAlgorithmVersion(in->algorithm_version);
    surface->SetNumberOfSurfacePoints((unsigned long)in->point_count);
    surface->GetPointCoordinatesData().SetByteValue(reinterpret_cast<const char *>(in->points),
                                                    (uint32_t)point_bytes);
    if (in->normals) {
        surface->SetNumberOfVectors((unsigned long)in->point_count);
        surface->SetVectorDimensionality(3);
        surface->GetVectorCoordinateData().SetByteValue(reinterpret_cast<const char *>(in->normals),
                                                        (uint32_t)point_bytes);
    }
    gdcm::SmartPointer<gdcm::MeshPrimitive> prim = surface->GetMeshPrimitive();
    prim->SetPrimitiveType(gdcm::MeshPrimitive::TRIANGLE);
    prim->GetPrimitiveData().SetByteValue(reinterpret_cast<const char *>(in->triangles),
                                          (uint32_t)index_bytes);
    segment->AddSurface(surface);
    w.AddSegment(segment);

    // GDCM 3.0's "No segment label / algorithm name / version specified"
    // warnings test the wrong way round (they fire when the value IS set):
    // keep them off stderr while we write
    const bool warn = gdcm::Trace::GetWarningFlag();
    gdcm::Trace::WarningOff();
    const bool ok = w.Write();
    gdcm::Trace::SetWarning(warn);
    os.close();
    if (!ok || !os) {
        fail(err, errlen, ok ? "write failed (disk full?)"
                             : "GDCM could not write the Surface Segmentation");
        return -1;
    }
    return 0;
}

// ---- reading ----------------------------------------------------------------

std::string get(const gdcm::DataSet &ds, uint16_t group, uint16_t element)
{
    gdcm::Tag t(group, element);
    if (!ds.FindDataElement(t))
        return "";
    const gdcm::ByteValue *bv = ds.GetDataElement(t).GetByteValue();
    if (!bv)
        return "";
    std::string s(bv->GetPointer(), bv->GetLength());
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
        s.pop_back();
    return s;
}

void copy_uid(char *dst, const std::string &s)
{
    std::snprintf(dst, TT_GDCM_UID, "%s", s.c_str());
}

const gdcm::DataSet *first_item(const gdcm::DataSet &ds, uint16_t group, uint16_t element,
                                size_t *count = nullptr)
{
    gdcm::Tag t(group, element);
    if (count)
        *count = 0;
    if (!ds.FindDataElement(t))
        return nullptr;
    gdcm::SmartPointer<gdcm::SequenceOfItems> sq = ds.GetDataElement(t).GetValueAsSQ();
    if (!sq || sq->GetNumberOfItems() < 1)
        return nullptr;
    if (count)
        *count = sq->GetNumberOfItems();
    return &sq->GetItem(1).GetNestedDataSet();
}

const gdcm::ByteValue *bytes(const gdcm::DataSet &ds, uint16_t group, uint16_t element)
{
    gdcm::Tag t(group, element);
    return ds.FindDataElement(t) ? ds.GetDataElement(t).GetByteValue() : nullptr;
}

int read_impl(tt_context *ctx, const char *path, tt_gdcm_seg_read *out, char *err, size_t errlen)
{
    std::memset(out, 0, sizeof *out);
    gdcm::Reader r;
    r.SetFileName(path);
    if (!r.Read()) {
        fail(err, errlen, "not a DICOM file GDCM can read");
        return -1;
    }
    const gdcm::DataSet &ds = r.GetFile().GetDataSet();
    copy_uid(out->sop_class_uid, get(ds, 0x0008, 0x0016));
    copy_uid(out->sop_instance_uid, get(ds, 0x0008, 0x0018));
    copy_uid(out->series_uid, get(ds, 0x0020, 0x000E));
    copy_uid(out->study_uid, get(ds, 0x0020, 0x000D));
    copy_uid(out->frame_of_reference_uid, get(ds, 0x0020, 0x0052));
    copy_uid(out->transfer_syntax, get(r.GetFile().GetHeader(), 0x0002, 0x0010));
    if (const gdcm::DataSet *rs = first_item(ds, 0x0008, 0x1115)) {
        copy_uid(out->referenced_series_uid, get(*rs, 0x0020, 0x000E));
        first_item(*rs, 0x0008, 0x114A, &out->referenced_instances);
    }
    if (const gdcm::DataSet *seg = first_item(ds, 0x0062, 0x0002))
        copy_uid(out->label, get(*seg, 0x0062, 0x0005));

    const gdcm::DataSet *surf = first_item(ds, 0x0066, 0x0002);
    const gdcm::DataSet *pts = surf ? first_item(*surf, 0x0066, 0x0011) : nullptr;
    const gdcm::DataSet *prim = surf ? first_item(*surf, 0x0066, 0x0013) : nullptr;
    const gdcm::ByteValue *pbv = pts ? bytes(*pts, 0x0066, 0x0016) : nullptr;
    if (!pbv || pbv->GetLength() % 12) {
        fail(err, errlen, "no Surface Sequence with Point Coordinates Data (0066,0016)");
        return -1;
    }
    const gdcm::ByteValue *ibv = prim ? bytes(*prim, 0x0066, 0x0041) : nullptr;
    bool wide = true;
    if (!ibv && prim) {
        ibv = bytes(*prim, 0x0066, 0x0023); // retired 16-bit list
        wide = false;
    }
    size_t unit = wide ? 4 : 2;
    if (!ibv || ibv->GetLength() % (3 * unit)) {
        fail(err, errlen, "no Surface Mesh Primitives with a triangle point index list "
                          "(0066,0041) or (0066,0023)");
        return -1;
    }
    out->point_count = pbv->GetLength() / 12;
    out->triangle_count = ibv->GetLength() / (3 * unit);
    out->points = static_cast<float *>(tt_alloc(ctx, pbv->GetLength()));
    out->triangles = static_cast<uint32_t *>(tt_alloc(ctx, out->triangle_count * 3 * 4));
    if ((!out->points && out->point_count) || (!out->triangles && out->triangle_count)) {
        tt_free(ctx, out->points);
        tt_free(ctx, out->triangles);
        out->points = nullptr;
        out->triangles = nullptr;
        fail(err, errlen, "out of memory");
        return -1;
    }
    if (out->point_count)
        std::memcpy(out->points, pbv->GetPointer(), pbv->GetLength());
    for (size_t i = 0; i < 3 * out->triangle_count; i++) {
        if (wide) {
            uint32_t v;
            std::memcpy(&v, ibv->GetPointer() + 4 * i, 4);
            out->triangles[i] = v;
        } else {
            uint16_t v;
            std::memcpy(&v, ibv->GetPointer() + 2 * i, 2);
            out->triangles[i] = v;
        }
    }
    return 0;
}

// ---- labelmap Segmentation ---------------------------------------------------

// Binary values (US, UL, AT), little endian as the transfer syntax.
void put_binary(gdcm::DataSet &ds, uint16_t group, uint16_t element, gdcm::VR vr,
                const void *data, size_t bytes)
{
    gdcm::DataElement de(gdcm::Tag(group, element));
    de.SetVR(vr);
    de.SetByteValue(static_cast<const char *>(data), (uint32_t)bytes);
    ds.Replace(de);
}

void put_us(gdcm::DataSet &ds, uint16_t group, uint16_t element, uint16_t v)
{
    put_binary(ds, group, element, gdcm::VR::US, &v, 2);
}

// Dimension Index Pointer / Functional Group Pointer: a tag as AT.
void put_at(gdcm::DataSet &ds, uint16_t group, uint16_t element, uint16_t tg, uint16_t te)
{
    const uint16_t v[2] = {tg, te};
    put_binary(ds, group, element, gdcm::VR::AT, v, 4);
}

// DS values joined by '\', each in at most 16 characters.
std::string ds_values(const double *v, size_t n)
{
    std::string s;
    for (size_t i = 0; i < n; i++) {
        char buf[32];
        for (int prec = 10; prec > 1; prec--) {
            std::snprintf(buf, sizeof buf, "%.*g", prec, v[i] == 0 ? 0.0 : v[i]);
            if (std::strlen(buf) <= 16)
                break;
        }
        if (i)
            s += '\\';
        s += buf;
    }
    return s;
}

void put_code(gdcm::DataSet &ds, uint16_t group, uint16_t element, const char *value,
              const char *scheme, const char *meaning)
{
    gdcm::SmartPointer<gdcm::SequenceOfItems> sq = new_sequence(ds, group, element);
    gdcm::Item item = new_item();
    put(item.GetNestedDataSet(), 0x0008, 0x0100, gdcm::VR::SH, value);
    put(item.GetNestedDataSet(), 0x0008, 0x0102, gdcm::VR::SH, scheme);
    put(item.GetNestedDataSet(), 0x0008, 0x0104, gdcm::VR::LO, meaning);
    sq->AddItem(item);
}

void add_one(gdcm::DataSet &ds, uint16_t group, uint16_t element, gdcm::Item &item)
{
    gdcm::SmartPointer<gdcm::SequenceOfItems> sq = new_sequence(ds, group, element);
    sq->AddItem(item);
}

void put_segment(gdcm::DataSet &ds, const tt_gdcm_seg_input *in)
{
    gdcm::SmartPointer<gdcm::SequenceOfItems> segs = new_sequence(ds, 0x0062, 0x0002);
    gdcm::Item item = new_item();
    gdcm::DataSet &s = item.GetNestedDataSet();
    put_us(s, 0x0062, 0x0004, 1);
    put(s, 0x0062, 0x0005, gdcm::VR::LO, in->label);
    if (in->description && *in->description)
        put(s, 0x0062, 0x0006, gdcm::VR::ST, in->description);
    put(s, 0x0062, 0x0008, gdcm::VR::CS, "AUTOMATIC");
    put(s, 0x0062, 0x0009, gdcm::VR::LO, in->algorithm_name);
    put_code(s, 0x0062, 0x0003, "91723000", "SCT", "Anatomical Structure");
    put_code(s, 0x0062, 0x000F, in->type_code, in->type_scheme, in->type_meaning);
    std::vector<float> rgb = {in->color[0] / 255.f, in->color[1] / 255.f, in->color[2] / 255.f};
    std::vector<unsigned short> lab = gdcm::SurfaceHelper::RGBToRecommendedDisplayCIELab(rgb, 1.f);
    uint16_t l3[3] = {lab[0], lab[1], lab[2]};
    put_binary(s, 0x0062, 0x000D, gdcm::VR::US, l3, 6);
    segs->AddItem(item);
}

void put_dimensions(gdcm::DataSet &ds, const char *uid)
{
    gdcm::Item org = new_item();
    put(org.GetNestedDataSet(), 0x0020, 0x9164, gdcm::VR::UI, uid);
    add_one(ds, 0x0020, 0x9221, org);
    gdcm::SmartPointer<gdcm::SequenceOfItems> idx = new_sequence(ds, 0x0020, 0x9222);
    const uint16_t ptr[2][4] = {{0x0062, 0x000B, 0x0062, 0x000A}, {0x0020, 0x0032, 0x0020, 0x9113}};
    const char *label[2] = {"ReferencedSegmentNumber", "ImagePositionPatient"};
    for (int d = 0; d < 2; d++) {
        gdcm::Item item = new_item();
        gdcm::DataSet &s = item.GetNestedDataSet();
        put(s, 0x0020, 0x9164, gdcm::VR::UI, uid);
        put_at(s, 0x0020, 0x9165, ptr[d][0], ptr[d][1]);
        put_at(s, 0x0020, 0x9167, ptr[d][2], ptr[d][3]);
        put(s, 0x0020, 0x9421, gdcm::VR::LO, label[d]);
        idx->AddItem(item);
    }
}

void put_shared_groups(gdcm::DataSet &ds, const tt_gdcm_labelseg_input *L)
{
    gdcm::Item shared = new_item();
    gdcm::DataSet &s = shared.GetNestedDataSet();
    gdcm::Item pm = new_item();
    put(pm.GetNestedDataSet(), 0x0028, 0x0030, gdcm::VR::DS, ds_values(L->pixel_spacing, 2).c_str());
    put(pm.GetNestedDataSet(), 0x0018, 0x0050, gdcm::VR::DS, ds_values(&L->slice_thickness, 1).c_str());
    put(pm.GetNestedDataSet(), 0x0018, 0x0088, gdcm::VR::DS, ds_values(&L->slice_thickness, 1).c_str());
    add_one(s, 0x0028, 0x9110, pm);
    gdcm::Item po = new_item();
    put(po.GetNestedDataSet(), 0x0020, 0x0037, gdcm::VR::DS, ds_values(L->orientation, 6).c_str());
    add_one(s, 0x0020, 0x9116, po);
    add_one(ds, 0x5200, 0x9229, shared);
}

void put_frame_groups(gdcm::DataSet &ds, const tt_gdcm_labelseg_input *L)
{
    const tt_gdcm_seg_input *in = L->id;
    gdcm::SmartPointer<gdcm::SequenceOfItems> per = new_sequence(ds, 0x5200, 0x9230);
    for (size_t f = 0; f < L->frames; f++) {
        gdcm::Item item = new_item();
        gdcm::DataSet &s = item.GetNestedDataSet();
        gdcm::Item fc = new_item();
        const uint32_t index[2] = {1, (uint32_t)(f + 1)};
        put_binary(fc.GetNestedDataSet(), 0x0020, 0x9157, gdcm::VR::UL, index, 8);
        add_one(s, 0x0020, 0x9111, fc);
        gdcm::Item pp = new_item();
        put(pp.GetNestedDataSet(), 0x0020, 0x0032, gdcm::VR::DS,
            ds_values(L->positions + 3 * f, 3).c_str());
        add_one(s, 0x0020, 0x9113, pp);
        gdcm::Item si = new_item();
        put_us(si.GetNestedDataSet(), 0x0062, 0x000B, 1);
        add_one(s, 0x0062, 0x000A, si);
        if (L->frame_sources) {
            gdcm::Item der = new_item();
            gdcm::DataSet &d = der.GetNestedDataSet();
            put_code(d, 0x0008, 0x9215, "113076", "DCM", "Segmentation");
            gdcm::Item src = new_item();
            gdcm::DataSet &r = src.GetNestedDataSet();
            put(r, 0x0008, 0x1150, gdcm::VR::UI, in->source_sop_class_uid);
            put(r, 0x0008, 0x1155, gdcm::VR::UI, L->frame_sources + TT_GDCM_UID * f);
            put_code(r, 0x0040, 0xA170, "121322", "DCM",
                     "Source image for image processing operation");
            add_one(d, 0x0008, 0x2112, src);
            add_one(s, 0x0008, 0x9124, der);
        }
        per->AddItem(item);
    }
}

int write_labelmap_impl(const tt_gdcm_labelseg_input *L, const char *path, char *err,
                        size_t errlen)
{
    const tt_gdcm_seg_input *in = L->id;
    const uint64_t pixels = (uint64_t)L->rows * L->columns * L->frames;
    const uint64_t bytes = (pixels + 7) / 8;
    if (bytes + 1 > 0xFFFFFFF0u || L->rows > 0xFFFF || L->columns > 0xFFFF) {
        fail(err, errlen, "labelmap too large for one DICOM object (4 GiB, 65535 rows or columns)");
        return -1;
    }
    std::ofstream os(path, std::ios::out | std::ios::binary | std::ios::trunc);
    if (!os) {
        fail(err, errlen, std::string("cannot create: ") + std::strerror(errno));
        return -1;
    }
    gdcm::Writer w;
    w.SetStream(os);
    gdcm::File &file = w.GetFile();
    file.GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
    gdcm::DataSet &ds = file.GetDataSet();
    put_identity(ds, in, "1.2.840.10008.5.1.4.1.1.66.4");
    // Segmentation Image: Content Identification, image type, pixels
    put(ds, 0x0008, 0x0008, gdcm::VR::CS, "DERIVED\\PRIMARY");
    put(ds, 0x0020, 0x0013, gdcm::VR::IS, "1");
    put(ds, 0x0070, 0x0080, gdcm::VR::CS, in->content_label);
    put(ds, 0x0070, 0x0081, gdcm::VR::LO, in->description ? in->description : "");
    put(ds, 0x0070, 0x0084, gdcm::VR::PN, "");
    put(ds, 0x0008, 0x0023, gdcm::VR::DA, in->content_date);
    put(ds, 0x0008, 0x0033, gdcm::VR::TM, in->content_time);
    put_us(ds, 0x0028, 0x0002, 1);
    put(ds, 0x0028, 0x0004, gdcm::VR::CS, "MONOCHROME2");
    put(ds, 0x0028, 0x0008, gdcm::VR::IS, std::to_string(L->frames).c_str());
    put_us(ds, 0x0028, 0x0010, (uint16_t)L->rows);
    put_us(ds, 0x0028, 0x0011, (uint16_t)L->columns);
    put_us(ds, 0x0028, 0x0100, 1);
    put_us(ds, 0x0028, 0x0101, 1);
    put_us(ds, 0x0028, 0x0102, 0);
    put_us(ds, 0x0028, 0x0103, 0);
    put(ds, 0x0028, 0x2110, gdcm::VR::CS, "00");
    put(ds, 0x0062, 0x0001, gdcm::VR::CS, "BINARY");
    put_segment(ds, in);
    put_common_instance_reference(ds, in);
    put_dimensions(ds, L->dimension_uid);
    put_shared_groups(ds, L);
    put_frame_groups(ds, L);
    std::vector<char> pix(bytes + (bytes & 1), 0);
    std::memcpy(pix.data(), L->bits, bytes);
    put_binary(ds, 0x7FE0, 0x0010, gdcm::VR::OB, pix.data(), pix.size());
    const bool ok = w.Write();
    os.close();
    if (!ok || !os) {
        fail(err, errlen, ok ? "write failed (disk full?)" : "GDCM could not write the Segmentation");
        return -1;
    }
    return 0;
}

// Unsigned 16-bit value of a US element, 0 when absent.
unsigned get_us(const gdcm::DataSet &ds, uint16_t group, uint16_t element)
{
    const gdcm::ByteValue *bv = bytes(ds, group, element);
    if (!bv || bv->GetLength() < 2)
        return 0;
    uint16_t v;
    std::memcpy(&v, bv->GetPointer(), 2);
    return v;
}

// n DS values of an element; false when fewer are there.
bool get_ds(const gdcm::DataSet &ds, uint16_t group, uint16_t element, double *v, int n)
{
    std::string s = get(ds, group, element);
    const char *p = s.c_str();
    for (int i = 0; i < n; i++) {
        char *end = nullptr;
        v[i] = std::strtod(p, &end);
        if (end == p)
            return false;
        p = *end == '\\' ? end + 1 : end;
    }
    return true;
}

int read_labelmap_impl(tt_context *ctx, const char *path, tt_gdcm_labelseg_read *out, char *err,
                       size_t errlen)
{
    std::memset(out, 0, sizeof *out);
    gdcm::Reader r;
    r.SetFileName(path);
    if (!r.Read()) {
        fail(err, errlen, "not a DICOM file GDCM can read");
        return -1;
    }
    const gdcm::DataSet &ds = r.GetFile().GetDataSet();
    copy_uid(out->sop_class_uid, get(ds, 0x0008, 0x0016));
    copy_uid(out->sop_instance_uid, get(ds, 0x0008, 0x0018));
    copy_uid(out->series_uid, get(ds, 0x0020, 0x000E));
    copy_uid(out->study_uid, get(ds, 0x0020, 0x000D));
    copy_uid(out->frame_of_reference_uid, get(ds, 0x0020, 0x0052));
    copy_uid(out->transfer_syntax, get(r.GetFile().GetHeader(), 0x0002, 0x0010));
    std::snprintf(out->segmentation_type, sizeof out->segmentation_type, "%s",
                  get(ds, 0x0062, 0x0001).c_str());
    if (const gdcm::DataSet *rs = first_item(ds, 0x0008, 0x1115)) {
        copy_uid(out->referenced_series_uid, get(*rs, 0x0020, 0x000E));
        first_item(*rs, 0x0008, 0x114A, &out->referenced_instances);
    }
    if (const gdcm::DataSet *seg = first_item(ds, 0x0062, 0x0002))
        copy_uid(out->label, get(*seg, 0x0062, 0x0005));
    out->rows = get_us(ds, 0x0028, 0x0010);
    out->columns = get_us(ds, 0x0028, 0x0011);
    out->bits_allocated = get_us(ds, 0x0028, 0x0100);
    out->frames = (size_t)std::strtoull(get(ds, 0x0028, 0x0008).c_str(), nullptr, 10);
    const gdcm::DataSet *shared = first_item(ds, 0x5200, 0x9229);
    const gdcm::DataSet *pm = shared ? first_item(*shared, 0x0028, 0x9110) : nullptr;
    const gdcm::DataSet *po = shared ? first_item(*shared, 0x0020, 0x9116) : nullptr;
    if (!pm || !po || !get_ds(*pm, 0x0028, 0x0030, out->pixel_spacing, 2) ||
        !get_ds(*po, 0x0020, 0x0037, out->orientation, 6)) {
        fail(err, errlen, "no shared Pixel Measures and Plane Orientation (5200,9229)");
        return -1;
    }
    gdcm::Tag pft(0x5200, 0x9230);
    gdcm::SmartPointer<gdcm::SequenceOfItems> per =
        ds.FindDataElement(pft) ? ds.GetDataElement(pft).GetValueAsSQ() : nullptr;
    const gdcm::ByteValue *pix = bytes(ds, 0x7FE0, 0x0010);
    if (!per || per->GetNumberOfItems() != out->frames || !pix || out->frames == 0) {
        fail(err, errlen, "Number of Frames, Per-frame Functional Groups (5200,9230) and "
                          "Pixel Data (7FE0,0010) do not agree");
        return -1;
    }
    out->positions = static_cast<double *>(tt_alloc(ctx, 3 * out->frames * sizeof(double)));
    out->bits = static_cast<uint8_t *>(tt_alloc(ctx, pix->GetLength() + 1));
    if (!out->positions || !out->bits) {
        tt_free(ctx, out->positions);
        tt_free(ctx, out->bits);
        out->positions = nullptr;
        out->bits = nullptr;
        fail(err, errlen, "out of memory");
        return -1;
    }
    for (size_t f = 0; f < out->frames; f++) {
        const gdcm::DataSet &item = per->GetItem(f + 1).GetNestedDataSet();
        const gdcm::DataSet *pp = first_item(item, 0x0020, 0x9113);
        if (!pp || !get_ds(*pp, 0x0020, 0x0032, out->positions + 3 * f, 3)) {
            tt_free(ctx, out->positions);
            tt_free(ctx, out->bits);
            out->positions = nullptr;
            out->bits = nullptr;
            fail(err, errlen, "frame " + std::to_string(f + 1) + " has no Image Position (Patient)");
            return -1;
        }
    }
    out->bytes = pix->GetLength();
    std::memcpy(out->bits, pix->GetPointer(), out->bytes);
    return 0;
}

} // namespace

extern "C" int tt_gdcm_write_surface_seg(const tt_gdcm_seg_input *in, const char *path, char *err,
                                         size_t errlen)
{
    try {
        return write_impl(in, path, err, errlen);
    } catch (const std::bad_alloc &) {
        fail(err, errlen, "out of memory");
        return TT_ADAPTER_NOMEM;
    } catch (const std::exception &e) {
        fail(err, errlen, std::string("GDCM: ") + e.what());
    } catch (...) {
        fail(err, errlen, "GDCM: unknown exception");
    }
    return -1;
}

extern "C" int tt_gdcm_read_surface_seg(tt_context *ctx, const char *path, tt_gdcm_seg_read *out,
                                        char *err, size_t errlen)
{
    try {
        return read_impl(ctx, path, out, err, errlen);
    } catch (const std::bad_alloc &) {
        fail(err, errlen, "out of memory");
        return TT_ADAPTER_NOMEM;
    } catch (const std::exception &e) {
        fail(err, errlen, std::string("GDCM: ") + e.what());
    } catch (...) {
        fail(err, errlen, "GDCM: unknown exception");
    }
    return -1;
}

extern "C" int tt_gdcm_write_labelmap_seg(const tt_gdcm_labelseg_input *in, const char *path,
                                          char *err, size_t errlen)
{
    try {
        return write_labelmap_impl(in, path, err, errlen);
    } catch (const std::exception &e) {
        fail(err, errlen, std::string("GDCM: ") + e.what());
    } catch (...) {
        fail(err, errlen, "GDCM: unknown exception");
    }
    return -1;
}

extern "C" int tt_gdcm_read_labelmap_seg(tt_context *ctx, const char *path,
                                         tt_gdcm_labelseg_read *out, char *err, size_t errlen)
{
    try {
        return read_labelmap_impl(ctx, path, out, err, errlen);
    } catch (const std::exception &e) {
        fail(err, errlen, std::string("GDCM: ") + e.what());
    } catch (...) {
        fail(err, errlen, "GDCM: unknown exception");
    }
    return -1;
}
