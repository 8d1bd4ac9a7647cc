// Thin adapter: ITK's vesselness, signed Maurer distance and Gaussian
// smoothing on plain float buffers.  No own algorithms here (see
// itk_filters.h for the contract).
#include "itk_filters.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <new>

#include "itkHessianToObjectnessMeasureImageFilter.h"
#include "itkImage.h"
#include "itkImportImageFilter.h"
#include "itkMultiScaleHessianBasedMeasureImageFilter.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"
#include "itkSmoothingRecursiveGaussianImageFilter.h"
#include "itkSymmetricSecondRankTensor.h"

namespace {

using FloatImage = itk::Image<float, 3>;
using MaskImage = itk::Image<unsigned char, 3>;

template <typename Pixel>
typename itk::Image<Pixel, 3>::Pointer wrap(const Pixel *data, const size_t dim[3],
                                            const double spacing[3])
{
    using Image = itk::Image<Pixel, 3>;
    using Import = itk::ImportImageFilter<Pixel, 3>;
    typename Import::Pointer imp = Import::New();
    typename Import::SizeType size;
    typename Import::IndexType start;
    double sp[3];
    for (int a = 0; a < 3; ++a) {
        size[a] = dim[a];
        start[a] = 0;
        sp[a] = spacing[a];
    }
    typename Import::RegionType region;
    region.SetIndex(start);
    region.SetSize(size);
    imp->SetRegion(region);
    imp->SetSpacing(sp);
    const size_t n = dim[0] * dim[1] * dim[2];
    // ITK does not write through an imported buffer it does not own.
    imp->SetImportPointer(const_cast<Pixel *>(data), n, false);
    imp->Update();
    typename Image::Pointer img = imp->GetOutput();
    img->DisconnectPipeline();
    return img;
}

template <typename Image>
void copy_out(const Image *img, typename Image::PixelType *out, size_t n)
{
    std::memcpy(out, img->GetBufferPointer(), n * sizeof(typename Image::PixelType));
}

void message(const char *what, char *err, size_t errlen)
{
    if (err && errlen) {
        std::strncpy(err, what, errlen - 1);
        err[errlen - 1] = 0;
    }
}

void set_threads(itk::ProcessObject *f, int threads)
{
    if (threads > 0)
        f->SetNumberOfWorkUnits(static_cast<itk::ThreadIdType>(threads));
}

} // namespace

extern "C" int tt_itk_vesselness(const float *image, const size_t dim[3],
                                 const double spacing[3], const tt_itk_vesselness_params *p,
                                 float *measure, float *best_sigma, char *err, size_t errlen)
{
    try {
        if (p->threads > 0)
            itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(
                static_cast<itk::ThreadIdType>(p->threads));
        using Hessian = itk::SymmetricSecondRankTensor<double, 3>;
        using HessianImage = itk::Image<Hessian, 3>;
        using Objectness = itk::HessianToObjectnessMeasureImageFilter<HessianImage, FloatImage>;
        using MultiScale =
            itk::MultiScaleHessianBasedMeasureImageFilter<FloatImage, HessianImage, FloatImage>;
        FloatImage::Pointer in = wrap<float>(image, dim, spacing);
        Objectness::Pointer obj = Objectness::New();
        obj->SetObjectDimension(1);
        obj->SetBrightObject(true);
        obj->SetScaleObjectnessMeasure(false);
        obj->SetAlpha(p->alpha);
        obj->SetBeta(p->beta);
        obj->SetGamma(p->gamma);
        MultiScale::Pointer ms = MultiScale::New();
        ms->SetInput(in);
        ms->SetHessianToMeasureFilter(obj);
        ms->SetSigmaMinimum(p->sigma_min_mm);
        ms->SetSigmaMaximum(std::max(p->sigma_max_mm, p->sigma_min_mm));
        ms->SetNumberOfSigmaSteps(std::max(1u, p->steps));
        ms->SetSigmaStepMethodToLogarithmic();
        ms->SetNonNegativeHessianBasedMeasure(true);
        ms->SetGenerateScalesOutput(best_sigma != nullptr);
        ms->SetGenerateHessianOutput(false);
        set_threads(ms, p->threads);
        ms->Update();
        const size_t n = dim[0] * dim[1] * dim[2];
        copy_out(ms->GetOutput(), measure, n);
        if (best_sigma)
            copy_out(ms->GetScalesOutput(), best_sigma, n);
        return 0;
    } catch (const std::bad_alloc &) {
        message("out of memory", err, errlen);
        return TT_ADAPTER_NOMEM;
    } catch (const itk::MemoryAllocationError &) {
        message("out of memory", err, errlen);
        return TT_ADAPTER_NOMEM;
    } catch (const std::exception &e) {
        message(e.what(), err, errlen);
        return -1;
    }
}

extern "C" int tt_itk_signed_distance(const unsigned char *mask, const size_t dim[3],
                                      const double spacing[3], int threads, float *dist,
                                      char *err, size_t errlen)
{
    try {
        using Maurer = itk::SignedMaurerDistanceMapImageFilter<MaskImage, FloatImage>;
        MaskImage::Pointer in = wrap<unsigned char>(mask, dim, spacing);
        Maurer::Pointer f = Maurer::New();
        f->SetInput(in);
        f->SetBackgroundValue(0);
        f->SetInsideIsPositive(true);
        f->SetSquaredDistance(false);
        f->SetUseImageSpacing(true);
        set_threads(f, threads);
        f->Update();
        copy_out(f->GetOutput(), dist, dim[0] * dim[1] * dim[2]);
        return 0;
    } catch (const std::bad_alloc &) {
        message("out of memory", err, errlen);
        return TT_ADAPTER_NOMEM;
    } catch (const itk::MemoryAllocationError &) {
        message("out of memory", err, errlen);
        return TT_ADAPTER_NOMEM;
    } catch (const std::exception &e) {
        message(e.what(), err, errlen);
        return -1;
    }
}

extern "C" int tt_itk_gaussian(const float *in, const size_t dim[3], const double spacing[3],
                               double sigma_mm, int threads, float *out, char *err,
                               size_t errlen)
{
    try {
        using Smooth = itk::SmoothingRecursiveGaussianImageFilter<FloatImage, FloatImage>;
        FloatImage::Pointer img = wrap<float>(in, dim, spacing);
        Smooth::Pointer f = Smooth::New();
        f->SetInput(img);
        f->SetSigma(sigma_mm);
        set_threads(f, threads);
        f->Update();
        copy_out(f->GetOutput(), out, dim[0] * dim[1] * dim[2]);
        return 0;
    } catch (const std::bad_alloc &) {
        message("out of memory", err, errlen);
        return TT_ADAPTER_NOMEM;
    } catch (const itk::MemoryAllocationError &) {
        message("out of memory", err, errlen);
        return TT_ADAPTER_NOMEM;
    } catch (const std::exception &e) {
        message(e.what(), err, errlen);
        return -1;
    }
}
