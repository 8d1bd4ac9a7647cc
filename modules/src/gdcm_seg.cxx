// Thin adapter: DICOM Surface Segmentation through GDCM 3.0 (see gdcm_seg.h).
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

#include <cerrno>
#include <cstdio>
#include <fstream>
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

    // SOP Common
    put(ds, 0x0008, 0x0016, gdcm::VR::UI, "1.2.840.10008.5.1.4.1.1.66.5");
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
    // Surface Segmentation: Content Identification
    put(ds, 0x0020, 0x0013, gdcm::VR::IS, "1");
    put(ds, 0x0070, 0x0080, gdcm::VR::CS, in->content_label);
    put(ds, 0x0070, 0x0081, gdcm::VR::LO, in->description ? in->description : "");
    put(ds, 0x0070, 0x0084, gdcm::VR::PN, "");
    put(ds, 0x0008, 0x0023, gdcm::VR::DA, in->content_date);
    put(ds, 0x0008, 0x0033, gdcm::VR::TM, in->content_time);
    // Common Instance Reference: the source series and its instances
    if (in->source_instance_count > 0) {
        gdcm::SmartPointer<gdcm::SequenceOfItems> rs = new_sequence(ds, 0x0008, 0x1115);
        gdcm::Item series = new_item();
        put(series.GetNestedDataSet(), 0x0020, 0x000E, gdcm::VR::UI, in->source_series_uid);
        gdcm::SmartPointer<gdcm::SequenceOfItems> ri =
            new_sequence(series.GetNestedDataSet(), 0x0008, 0x114A);
        put_instances(*ri, in);
        rs->AddItem(series);
    }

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
