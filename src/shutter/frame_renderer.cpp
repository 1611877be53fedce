#include "shutter/frame_renderer.h"

#include "core/cache/frame_cache.h"
#include "gpu/select.h"

namespace tl::shutter {

namespace {
// Static annotations keep each pixel's weights (2 floats per frame of the window) up to this.
constexpr std::size_t kWeightBudget = std::size_t(512) << 20;
}  // namespace

ShutterFrameRenderer::ShutterFrameRenderer() = default;
ShutterFrameRenderer::~ShutterFrameRenderer() = default;

Status ShutterFrameRenderer::setDocument(const LoadedDocument& doc, const RenderOptions& options, Progress& progress) {
    auto d = readShutterDocument(doc);
    if (!d) return d.error();
    {
        auto probe = openFrameSource(doc.resolve(d->input.path));
        if (!probe) return probe.error();
        const SourceInfo& in = (*probe)->info();
        if (Status s = checkCoordinatesInFrame(*d, in.width, in.height, doc.at()); !s) return s;
    }
    auto prepared = prepareFullExposure(doc, *d, options.noPrepare, options.quiet, progress);
    if (!prepared) return prepared.error();
    if (!m_source || prepared->path != m_prepared.path || !(prepared->colorSpace == m_prepared.colorSpace)) {
        auto source = openFrameSource(prepared->path);
        if (!source) return source.error();
        m_source = std::move(*source);
        m_box.reset();
        m_weights.reset();
    }
    m_prepared = *prepared;
    if (options.gpu != m_gpu || (!m_gpuSum && options.gpu != "none" && options.gpu != "")) {
        auto choice = gpu::parseGpuChoice(options.gpu);
        if (!choice) return choice.error();
        auto context = gpu::acquire(*choice, !options.quiet);
        if (!context) return context.error();
        m_gpuSum.reset();
        if (*context) {
            auto r = temporal::GpuTemporalSum::create();
            if (!r) return r.error();
            m_gpuSum = std::make_unique<temporal::GpuTemporalSum>(std::move(*r));
        }
        m_gpu = options.gpu;
    }
    // A new window, interpolation or normalization makes a new set (and LUT) at the next frame.
    if (d->window != m_doc.window || d->interpolation != m_setSettings || d->normalize != m_doc.normalize) {
        m_set.reset();
        m_current.clear();
    }
    m_setSettings = d->interpolation;
    m_doc = std::move(*d);
    m_ip = {m_doc.interpolation.iterations, m_doc.interpolation.method != temporal::InterpolationMethod::Naive};
    m_outputFrames = outputFrameCount(m_doc, m_source->info().frameCount);
    return {};
}

Status ShutterFrameRenderer::renderUniform(const temporal::ShutterFunction& s, int t, Image& out) {
    const ShutterDocument& d = m_doc;
    FrameSource& src = *m_source;
    const SourceInfo& info = src.info();
    int first = 0, len = 0;
    if (temporal::isBoxShutter(s, &first, &len) && len >= 8) {
        // Running sum over time: exact in fixed point, so any path gives the same bits.
        m_last = "box";
        const int start = t + first;
        if (!m_box || m_box->width() != len) m_box = std::make_unique<temporal::BoxRunningSum>(len);
        std::vector<FramePtr> keep;
        auto views = [&](int a, int n) -> Expected<std::vector<ConstImageView>> {
            std::vector<ConstImageView> v;
            for (int k = a; k < a + n; ++k) {
                auto f = linearFrame(src, k, m_prepared.colorSpace);
                if (!f) return f.error();
                keep.push_back(*f);
                v.push_back((*f)->view());
            }
            return v;
        };
        const int adv = start - m_box->start();
        if (m_box->start() >= 0 && adv > 0 && 2 * adv < len) {
            auto leaving = views(m_box->start(), adv);
            if (!leaving) return leaving.error();
            auto entering = views(m_box->start() + len, adv);
            if (!entering) return entering.error();
            if (Status st = m_box->advance(*leaving, *entering); !st) return st;
        } else if (m_box->start() != start) {
            auto all = views(start, len);
            if (!all) return all.error();
            if (Status st = m_box->reset(start, *all); !st) return st;
        }
        const double scale = d.normalize ? 1.0 / len : s.weights[static_cast<std::size_t>(first)];
        return m_box->write(out.view(), scale);
    }
    m_last = "sum";
    std::vector<FramePtr> frames;
    std::vector<ConstImageView> views;
    for (int k = 0; k < d.window; ++k) {
        if (s.weights[static_cast<std::size_t>(k)] == 0.f) {  // a zero weight reads nothing
            views.push_back(ConstImageView());
            continue;
        }
        auto f = linearFrame(src, t + k, m_prepared.colorSpace);
        if (!f) return f.error();
        frames.push_back(*f);
        views.push_back((*f)->view());
    }
    // shutterSum skips zero weights; give it a real view there of the right shape.
    for (auto& v : views)
        if (v.empty()) v = frames.empty() ? ConstImageView() : frames.front()->view();
    if (frames.empty()) {
        out = Image(info.width, info.height, info.channels, PixelType::Float);
        return {};
    }
    return temporal::shutterSum(s, views, out.view(), d.normalize);
}

Status ShutterFrameRenderer::render(int i, Image& out) {
    if (!m_source) return Error::internal("the shutter renderer has no document");
    const ShutterDocument& d = m_doc;
    FrameSource& src = *m_source;
    const SourceInfo& info = src.info();
    if (out.width() != info.width || out.height() != info.height || out.channels() != info.channels ||
        out.type() != PixelType::Float)
        out = Image(info.width, info.height, info.channels, PixelType::Float);
    const int W = d.window, N = static_cast<int>(d.shutters.size()) + 1;
    const temporal::TemporalSumParams sp{d.interpolation.method, m_ip, d.normalize};
    const int t = outputToInput(d, i);
    std::vector<temporal::ShutterFunction> shutters;
    shutters.push_back(evaluateShutter(d.defaultShutter, t, m_ip));
    for (const auto& s : d.shutters) shutters.push_back(evaluateShutter(s, t, m_ip));
    ShapeSet shapes = activeShapes(d, t, info.width, info.height);
    bool uniform = true;
    for (int k = 1; k < N; ++k) uniform &= shapes[static_cast<std::size_t>(k)].empty();
    if (uniform) return renderUniform(shutters[0], t, out);

    std::string what;
    if (!m_set || m_current != shutters) {
        m_set = std::make_unique<temporal::ShutterSet>(shutters);
        m_lut.reset();
        if (d.interpolation.method == temporal::InterpolationMethod::Lut && N <= temporal::ShutterLut::kMaxShutters)
            m_lut = std::make_unique<temporal::ShutterLut>(*m_set, d.interpolation.lutResolution, m_ip);
        m_current = shutters;
        ++m_setVersion;
        m_weights.reset();
        what += "set, ";
    }
    SilentProgress solverProgress;
    const int solvesBefore = m_coefficients.solves();
    auto map = m_coefficients.get(shapes, info.width, info.height, d.interpolation.aggregate2x2, d.diffusion, solverProgress);
    if (!map) return map.error();
    if (m_coefficients.solves() != solvesBefore) what += "coefficients, ";
    std::vector<FramePtr> frames;
    std::vector<ConstImageView> views;
    for (int k = 0; k < W; ++k) {
        auto f = linearFrame(src, t + k, m_prepared.colorSpace);
        if (!f) return f.error();
        frames.push_back(*f);
        views.push_back((*f)->view());
    }
    const bool same = m_coefficients.solves() == m_lastSolve && m_setVersion == m_lastSetVersion;
    if (!same) m_weights.reset();
    m_lastSolve = m_coefficients.solves();
    m_lastSetVersion = m_setVersion;
    if (m_gpuSum) {
        m_last = what + "gpu sum";
        return m_gpuSum->run(*m_set, **map, views, t, out.view(), sp);
    }
    const std::size_t need = static_cast<std::size_t>((*map)->width) * (*map)->height * W * sizeof(float) * 2;
    if (same && !m_weights && need <= kWeightBudget) {
        auto pw = temporal::precomputeWeights(*m_set, **map, info.width, info.height, sp, m_lut.get());
        if (!pw) return pw.error();
        m_weights = std::make_unique<temporal::PixelWeights>(std::move(*pw));
        what += "weights, ";
    }
    if (m_weights) {
        m_last = what + "weighted sum";
        return temporal::temporalSum(*m_weights, views, out.view());
    }
    m_last = what + "per-pixel sum";
    return temporal::temporalSum(*m_set, **map, views, out.view(), sp, m_lut.get());
}

}  // namespace tl::shutter
