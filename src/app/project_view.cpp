#include "app/project_view.h"

#include <QAction>
#include <QActionGroup>
#include <QComboBox>
#include <QCryptographicHash>
#include <QDir>
#include <QDoubleSpinBox>
#include <QSpinBox>
#include <QFile>
#include <QFileInfo>
#include <QKeyEvent>
#include <QLabel>
#include <QPointer>
#include <QScrollArea>
#include <QSplitter>
#include <QStandardPaths>
#include <QSignalBlocker>
#include <QToolBar>
#include <QToolButton>
#include <QVBoxLayout>

#include <cmath>

#include "app/commands/set_field.h"
#include "app/editing/edit_session.h"
#include "app/editing/inspector.h"
#include "app/editing/keyframe_lanes.h"
#include "app/editing/timeline_strips.h"
#include "app/editing/outliner.h"
#include "app/editing/tool_options.h"
#include "app/editing/viewport_tools.h"
#include "app/editors/editors.h"
#include "app/frame_reader.h"
#include "app/job.h"
#include "app/modes.h"
#include "app/preferences.h"
#include "app/project.h"
#include "app/timeline.h"
#include "app/viewport.h"
#include "core/color/transfer.h"
#include "core/document/mode_registry.h"
#include "core/io/image_io.h"

namespace tl::app {

namespace {
/// A side panel: its title bar over its content.
QWidget* titledPanel(const QString& title, QWidget* content) {
    auto* box = new QWidget;
    auto* column = new QVBoxLayout(box);
    column->setContentsMargins(0, 0, 0, 0);
    column->setSpacing(0);
    auto* label = new QLabel("  " + title);
    label->setObjectName("panelTitle");
    column->addWidget(label);
    column->addWidget(content, 1);
    return box;
}
}  // namespace

ProjectView::ProjectView(std::unique_ptr<Project> project, const StudioMode& page, JobRunner* jobs, QWidget* parent)
    : QWidget(parent), m_project(std::move(project)), m_page(page), m_jobs(jobs) {
    auto* column = new QVBoxLayout(this);
    column->setContentsMargins(0, 0, 0, 0);
    column->setSpacing(0);
    m_toolBar = new QToolBar;
    m_toolBar->setIconSize(QSize(16, 16));
    column->addWidget(m_toolBar);

    auto* split = new QSplitter(Qt::Horizontal);
    split->setChildrenCollapsible(false);
    auto* centre = new QWidget;
    auto* centreColumn = new QVBoxLayout(centre);
    centreColumn->setContentsMargins(0, 0, 0, 0);
    centreColumn->setSpacing(0);
    m_viewport = new Viewport;
    m_toolOptionsRow = new QWidget;  // the active tool's options, when it has any (below)
    centreColumn->addWidget(m_toolOptionsRow);
    centreColumn->addWidget(m_viewport, 1);
    m_timeline = new Timeline;
    centreColumn->addWidget(m_timeline);
    split->addWidget(centre);
    editors::registerModeEditors();
    m_session = new editing::EditSession(m_project.get(), this);
    m_tools = new editing::ViewportTools(m_viewport, m_session, this);
    {
        // What the active tool's next item is made with, in a row of its own over the viewer.
        auto* row = new QHBoxLayout(m_toolOptionsRow);
        row->setContentsMargins(0, 2, 0, 2);
        // The options scroll sideways rather than widen the window.
        auto* options = new QScrollArea;
        options->setWidget(new editing::ToolOptionsBar(m_tools));
        options->setWidgetResizable(true);
        options->setFrameShape(QFrame::NoFrame);
        options->setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);
        options->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
        options->setFixedHeight(QDoubleSpinBox().sizeHint().height() + style()->pixelMetric(QStyle::PM_ScrollBarExtent) + 6);
        options->setMinimumWidth(120);
        row->addWidget(options, 1);
        if (const editing::EditorSpec* spec = m_session->spec()) {
            // The document's values in stops and the mode's overlay layers, at the row's end.
            for (const editing::StopsField& f : spec->stopsFields) addStopsField(row, f);
            for (const editing::PageWindow& w : spec->pageWindows) {
                // A window of the page's own, made the first time it is shown.
                auto* a = new QAction(w.label, this);
                a->setObjectName("window-" + w.id);
                a->setCheckable(true);
                a->setToolTip(w.tip);
                connect(a, &QAction::toggled, this, [this, a, make = w.make](bool on) {
                    QWidget*& win = m_pageWindows[a->objectName()];
                    if (!win && on) {
                        win = make(m_session);
                        win->setParent(this, Qt::Tool);
                        win->resize(win->sizeHint());
                    }
                    if (win) win->setVisible(on);
                });
                auto* button = new QToolButton;
                button->setDefaultAction(a);
                row->addWidget(button);
            }
            if (!spec->quickPreviewLabel.isEmpty()) {
                // The quick frame always (else only while playing), e.g. retime's holes unfilled.
                auto* a = new QAction(spec->quickPreviewLabel, this);
                a->setObjectName("quick-preview");
                a->setCheckable(true);
                a->setToolTip("B shows the quick, incomplete frame; off: the complete frame when the timeline stops");
                connect(a, &QAction::toggled, this, [this](bool on) {
                    m_quickPreview = on;
                    if (canRender()) schedulePreview();
                });
                auto* button = new QToolButton;
                button->setDefaultAction(a);
                row->addWidget(button);
            }
            if (spec->outputTimeline) {
                // The timeline walks the output's frames (each at its input frame), or the input's.
                auto* a = new QAction("Output frames", this);
                a->setObjectName("timeline-output");
                a->setCheckable(true);
                a->setChecked(m_timelineShowsOutput);
                a->setToolTip("The timeline shows the output's frames; off: the input's frames, and the render at each");
                connect(a, &QAction::toggled, this, [this](bool on) { setTimelineShowsOutput(on); });
                auto* button = new QToolButton;
                button->setDefaultAction(a);
                row->addWidget(button);
            }
            for (const editing::OverlayLayer& o : spec->overlays) {
                auto* a = new QAction(o.label, this);
                a->setObjectName("overlay-" + o.id);
                a->setCheckable(true);
                a->setChecked(m_tools->overlayShown(o.id));
                a->setToolTip(o.tip);
                connect(a, &QAction::toggled, this, [this, id = o.id](bool on) { m_tools->setOverlayShown(id, on); });
                auto* button = new QToolButton;
                button->setDefaultAction(a);
                row->addWidget(button);
                if (o.adjustableOpacity) {
                    // The layer's opacity in percent, beside its toggle.
                    auto* opacity = new QSpinBox;
                    opacity->setObjectName("overlay-opacity-" + o.id);
                    opacity->setRange(0, 100);
                    opacity->setSuffix(" %");
                    opacity->setValue(int(std::lround(m_tools->overlayOpacity(o.id) * 100)));
                    opacity->setToolTip("Opacity of " + o.label.toLower());
                    connect(opacity, &QSpinBox::valueChanged, this, [this, id = o.id](int v) { m_tools->setOverlayOpacity(id, v / 100.0); });
                    row->addWidget(opacity);
                }
            }
        }
    }
    m_session->setMarks([this] {
        return std::pair<double, double>{m_session->itemTimeOf(m_timeline->inMark()), m_session->itemTimeOf(m_timeline->outMark())};
    });
    m_lanes = new editing::KeyframeLanes(m_session, m_timeline);
    m_timeline->addRow(m_lanes);
    m_strips = new editing::TimelineStrips(m_session, m_timeline);
    m_timeline->addRow(m_strips);
    if (const editing::EditorSpec* spec = m_session->spec(); spec && spec->subscribe)
        spec->subscribe([strips = QPointer<editing::TimelineStrips>(m_strips)] {
            // From any thread: the strips are read again on theirs.
            if (strips) QMetaObject::invokeMethod(strips, [strips] { if (strips) strips->refresh(); }, Qt::QueuedConnection);
        });

    auto* side = new QWidget;
    side->setObjectName("propertiesSide");
    auto* sideColumn = new QVBoxLayout(side);
    sideColumn->setContentsMargins(0, 0, 0, 0);
    sideColumn->setSpacing(0);
    auto* sideSplit = new QSplitter(Qt::Vertical);
    sideSplit->setChildrenCollapsible(false);
    if (m_session->spec()) {
        m_outliner = new editing::Outliner(m_session);
        m_outliner->setFrameShape(QFrame::NoFrame);
        sideSplit->addWidget(titledPanel("Outliner", m_outliner));
    }
    m_inspector = new editing::Inspector(m_project.get(), m_session);
    connect(m_inspector, &editing::Inspector::jobRequested, this, &ProjectView::runItemJob);
    connect(m_session, &editing::EditSession::jobRequested, this, &ProjectView::runItemJob);
    m_inspectorScroll = new QScrollArea;
    m_inspectorScroll->setWidget(m_inspector);
    m_inspectorScroll->setWidgetResizable(true);
    // The fields fit the column (they wrap and shrink); a sideways scroll bar would hide them.
    m_inspectorScroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    m_inspectorScroll->setFrameShape(QFrame::NoFrame);
    sideSplit->addWidget(titledPanel("Inspector", m_inspectorScroll));
    if (m_outliner) sideSplit->setSizes({240, 420});
    sideColumn->addWidget(sideSplit, 1);
    m_info = new QLabel;
    m_info->setWordWrap(true);
    m_info->setObjectName("inputInfo");
    m_info->setContentsMargins(10, 8, 10, 8);
    m_info->setTextInteractionFlags(Qt::TextSelectableByMouse);
    sideColumn->addWidget(m_info);
    split->addWidget(side);
    split->setStretchFactor(0, 1);
    split->setStretchFactor(1, 0);
    split->setSizes({900, 300});
    column->addWidget(split, 1);

    auto* footer = new QWidget;
    footer->setObjectName("viewerFooter");
    auto* footerRow = new QHBoxLayout(footer);
    footerRow->setContentsMargins(8, 2, 8, 2);
    m_readout = new QLabel(" ");
    QFont mono("monospace");
    mono.setStyleHint(QFont::TypeWriter);
    mono.setPointSizeF(8.5);
    m_readout->setFont(mono);
    m_readout->setObjectName("pixelReadout");
    m_hint = new QLabel;
    m_hint->setObjectName("toolHint");
    // A long hint is cut at the footer's width (the tool tip has it whole), never widening the window.
    m_hint->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    m_hint->setText(m_tools->hint());
    m_hint->setToolTip(m_tools->hint());
    footerRow->addWidget(m_hint, 3);
    footerRow->addWidget(m_readout, 2);
    auto* zoomLabel = new QLabel;
    zoomLabel->setFont(mono);
    footerRow->addWidget(zoomLabel);
    column->addWidget(footer);

    connect(m_viewport, &Viewport::readoutChanged, this, [this](const QString& t) { m_readout->setText(t.isEmpty() ? " " : t); });
    connect(m_viewport, &Viewport::zoomChanged, zoomLabel, [zoomLabel](double z) { zoomLabel->setText(QString("%1%").arg(z * 100, 0, 'f', z < 0.1 ? 1 : 0)); });
    connect(m_timeline, &Timeline::frameChanged, this, &ProjectView::showFrame);
    connect(m_timeline, &Timeline::frameChanged, m_session, [this](int f) { m_session->setFrame(m_session->itemTimeOf(f)); });
    // Scrubbing renders the frame asked for; the newest request wins (a stale one is cancelled).
    connect(m_timeline, &Timeline::frameChanged, this, [this] {
        if (canRender() && previewsTimelineFrame()) schedulePreview();
    });
    connect(m_timeline, &Timeline::playingChanged, this, [this](bool playing) {
        if (playing) m_droppedPreviewFrames = 0;
        // Stopped: the complete frame replaces the quick one.
        if (!playing && m_frameRenderer && !m_quickPreview && canRender()) schedulePreview();
    });
    connect(m_tools, &editing::ViewportTools::hintChanged, m_hint, [this](const QString& hint) {
        m_hint->setText(hint);
        m_hint->setToolTip(hint);
    });
    // A live tool's item is previewed as it is drawn (light under the brush).
    connect(m_tools, &editing::ViewportTools::liveItemChanged, this, [this] {
        if (canRender()) schedulePreview();
    });
    connect(m_session, &editing::EditSession::viewStateChanged, this, [this] {
        // Hiding or showing an item changes what the preview renders.
        if (canRender() && m_session->previewRoot() != m_lastPreviewRoot) schedulePreview();
    });
    connect(m_project.get(), &Project::changed, this, &ProjectView::documentChanged);
    connect(m_project.get(), &Project::modifiedChanged, this, &ProjectView::titleChanged);
    connect(m_project.get(), &Project::pathChanged, this, &ProjectView::titleChanged);

    m_renderSoon.setSingleShot(true);
    // At once: the next event-loop turn, so several edits of one gesture make one render.
    m_renderSoon.setInterval(0);
    connect(&m_renderSoon, &QTimer::timeout, this, &ProjectView::renderPreview);
    connect(m_jobs, &JobRunner::finished, this, [this] {
        if (m_previewQueued && !m_jobs->isRunning()) m_renderSoon.start(0);
    });

    buildToolBar();
    openInput();
    if (canRender()) {
        m_viewport->setCompare(Viewport::Compare::SideBySide);
        m_compare->setCurrentIndex(2);
        renderPreview();
    } else {
        m_viewport->setPlaceholder(Viewport::B, "The " + m_project->mode() + " engine is not in this build yet: "
                                                 "the viewer shows the project's input.");
    }
}

ProjectView::~ProjectView() {
    // The page this view sits on may be going too: the project's last signals are not for it.
    m_project->disconnect(this);
    disconnect(m_project.get(), nullptr, nullptr, nullptr);
}

void ProjectView::buildToolBar() {
    auto add = [&](const QString& text, const QKeySequence& key, const QString& tip, auto slot) {
        auto* a = new QAction(text, this);
        a->setShortcut(key);
        a->setShortcutContext(Qt::WidgetWithChildrenShortcut);
        a->setToolTip(tip + (key.isEmpty() ? "" : "  (" + key.toString() + ")"));
        connect(a, &QAction::triggered, this, slot);
        addAction(a);
        return a;
    };
    m_toolBar->addWidget(new QLabel("  View "));
    m_compare = new QComboBox;
    m_compare->addItems({"A  input", "B  render", "A | B  side by side", "A / B  split wipe"});
    m_compare->setToolTip("What the viewer shows (keys A, Shift+B, S, W; T toggles A and B)");
    connect(m_compare, &QComboBox::currentIndexChanged, this, [this](int i) {
        static const Viewport::Compare modes[] = {Viewport::Compare::A, Viewport::Compare::B, Viewport::Compare::SideBySide,
                                                  Viewport::Compare::Wipe};
        m_viewport->setCompare(modes[std::clamp(i, 0, 3)]);
    });
    m_toolBar->addWidget(m_compare);
    m_toolBar->addSeparator();
    // The viewport tools this page offers, one active at a time (their keys work in the viewer).
    auto* tools = new QActionGroup(this);
    tools->setExclusive(true);
    for (const editing::ViewportTools::ToolEntry& t : m_tools->toolEntries()) {
        auto* a = new QAction(t.title, tools);
        a->setCheckable(true);
        a->setChecked(t.name == m_tools->toolNamed());
        a->setObjectName("tool-" + t.name);
        a->setToolTip(QString("%1  (%2)").arg(t.title).arg(t.key));
        connect(a, &QAction::triggered, this, [this, name = t.name] { m_tools->setToolNamed(name); });
        m_toolBar->addAction(a);
    }
    connect(m_tools, &editing::ViewportTools::toolChanged, this, [this, tools] {
        for (QAction* a : tools->actions())
            if (a->objectName() == "tool-" + m_tools->toolNamed()) a->setChecked(true);
    });
    m_toolBar->addSeparator();
    // Plain keys (F, 1, A, B, S, T, the transport keys) are handled in keyPressEvent, so a text or
    // number field with the focus keeps them.
    m_toolBar->addAction(add("Fit", QKeySequence(), "Fit the image in the viewer  (F)", [this] { m_viewport->setAutoFit(true); m_viewport->zoomToFit(); }));
    m_toolBar->addAction(add("1:1", QKeySequence(), "One image pixel per screen pixel  (1)", [this] { m_viewport->zoomOneToOne(); }));
    m_toolBar->addSeparator();
    m_toolBar->addWidget(new QLabel("  View exposure "));
    m_exposure = new QDoubleSpinBox;
    m_exposure->setRange(-16, 16);
    m_exposure->setSingleStep(0.5);
    m_exposure->setDecimals(1);
    m_exposure->setSuffix(" EV");
    m_exposure->setToolTip("Display exposure in stops (the image is not changed)");
    connect(m_exposure, &QDoubleSpinBox::valueChanged, m_viewport, &Viewport::setExposure);
    m_toolBar->addWidget(m_exposure);
    m_toolBar->addWidget(new QLabel("  Gamma "));
    m_gamma = new QDoubleSpinBox;
    m_gamma->setRange(0.1, 5);
    m_gamma->setSingleStep(0.1);
    m_gamma->setDecimals(2);
    m_gamma->setValue(1.0);
    m_gamma->setToolTip("Display gamma before the sRGB encode (1: none)");
    connect(m_gamma, &QDoubleSpinBox::valueChanged, m_viewport, &Viewport::setGamma);
    m_toolBar->addWidget(m_gamma);
    m_toolBar->addAction(add("Reset", QKeySequence(), "Exposure 0, gamma 1", [this] { m_exposure->setValue(0); m_gamma->setValue(1); }));
    m_toolBar->addSeparator();
    QAction* render = add("Render", QKeySequence("Ctrl+R"), "Render the preview again, from scratch", [this] {
        m_incremental.reset();  // files a drawing names may have changed on disk
        m_fullSizeNext = false;
        renderPreview();
    });
    render->setEnabled(canRender());
    m_toolBar->addAction(render);

}

void ProjectView::addStopsField(QHBoxLayout* row, const editing::StopsField& f) {
    row->addWidget(new QLabel("  " + f.label + " "));
    auto* box = new QDoubleSpinBox;
    box->setObjectName(QString::fromStdString("stops-" + f.pointer.substr(1)));
    box->setRange(-12, 12);
    box->setSingleStep(1.0 / 3.0);
    box->setDecimals(2);
    box->setSuffix(" EV");
    box->setMaximumWidth(90);
    box->setToolTip(f.tip + " (in stops: each is twice the light)");
    const std::string pointer = f.pointer;
    const double fallback = f.defaultValue;
    auto show = [this, box, pointer, fallback] {
        const nlohmann::json v = m_project->value(pointer);
        const double x = v.is_number() ? v.get<double>() : fallback;
        const QSignalBlocker quiet(box);
        box->setValue(std::log2(std::max(x, std::exp2(-12.0))));
    };
    show();
    auto gesture = std::make_shared<int>(newGestureId());
    connect(box, &QDoubleSpinBox::valueChanged, this, [this, pointer, gesture](double ev) {
        const double x = std::exp2(ev);
        const nlohmann::json after = std::round(x * 1e6) / 1e6;
        if (m_project->value(pointer) == after) return;
        m_project->undoStack()->push(new SetFieldCommand(m_project.get(), pointer, m_project->value(pointer), after, *gesture));
    });
    connect(box, &QDoubleSpinBox::editingFinished, this, [gesture] { *gesture = newGestureId(); });
    connect(m_project.get(), &Project::changed, box, [show, pointer](const QString& changed) {
        if (changed.isEmpty() || pointer.rfind(changed.toStdString(), 0) == 0 || changed.toStdString().rfind(pointer, 0) == 0) show();
    });
    row->addWidget(box);
}

void ProjectView::runItemJob(const QString& actionId, const editing::ItemRef& item) {
    const editing::EditorSpec* spec = m_session->spec();
    if (!spec) return;
    for (const editing::ItemAction& a : spec->itemActions) {
        if (a.id != actionId || !a.job) continue;
        // It goes before any preview: a preview waits for what it would show.
        if (m_jobs->isRunning()) {
            m_jobs->cancel();
            m_jobs->wait(60000);
        }
        const LoadedDocument doc = m_project->loaded();
        m_jobs->start(a.jobTitle.isEmpty() ? a.label(item, doc) : a.jobTitle,
                      [job = a.job, item, doc](Progress& p) { return job(item, doc, p); },
                      [self = QPointer<ProjectView>(this), this](const Status& s) {
                          if (!self) return;
                          if (!s && s.error().kind != ErrorKind::Cancelled) emit errorRaised(QString::fromStdString(s.error().message));
                          m_strips->refresh();
                          m_viewport->update();
                          if (canRender()) schedulePreview();
                      });
        return;
    }
}

void ProjectView::keyPressEvent(QKeyEvent* e) {
    // The tools first: their keys, Esc, Delete, the arrows while something is selected.
    if (m_tools->handleKey(e)) return e->accept();
    // A mode's item action by its key, for the selected item of its kind.
    if (const editing::EditorSpec* spec = m_session->spec(); spec && m_session->selection().size() == 1) {
        const editing::ItemRef r = m_session->selection().front();
        const bool ctrl = e->modifiers() & Qt::ControlModifier;
        for (const editing::ItemAction& a : spec->itemActions)
            if (!a.key.isNull() && a.kind == r.kind && a.ctrlKey == ctrl && QChar(e->key()).toUpper() == a.key.toUpper()) {
                if (a.job) runItemJob(a.id, r);
                else if (a.apply) {
                    if (auto edit = a.apply(r, m_project->loaded())) m_session->apply(*edit);
                    else emit errorRaised(QString::fromStdString(edit.error().message));
                }
                return e->accept();
            }
    }
    if (e->modifiers() & ~(Qt::KeypadModifier | Qt::ShiftModifier)) return QWidget::keyPressEvent(e);
    const bool shift = e->modifiers() & Qt::ShiftModifier;
    switch (e->key()) {
    case Qt::Key_Space: m_timeline->togglePlay(); break;
    case Qt::Key_K:
        for (const editing::ItemRef& r : m_session->selection()) m_session->setKeyHere(r);
        break;
    case Qt::Key_Comma: m_timeline->stepFrames(shift ? -10 : -1); break;
    case Qt::Key_Period: m_timeline->stepFrames(shift ? 10 : 1); break;
    case Qt::Key_L: m_timeline->shuttleForward(); break;
    case Qt::Key_J: m_timeline->shuttleBackward(); break;
    case Qt::Key_Left: m_timeline->stepFrames(e->modifiers() & Qt::ShiftModifier ? -10 : -1); break;
    case Qt::Key_Right: m_timeline->stepFrames(e->modifiers() & Qt::ShiftModifier ? 10 : 1); break;
    case Qt::Key_Home: m_timeline->goToStart(); break;
    case Qt::Key_End: m_timeline->goToEnd(); break;
    case Qt::Key_I: m_timeline->setInMark(); break;
    case Qt::Key_O: m_timeline->setOutMark(); break;
    case Qt::Key_F: m_viewport->setAutoFit(true); m_viewport->zoomToFit(); break;
    case Qt::Key_1: m_viewport->zoomOneToOne(); break;
    case Qt::Key_A: m_compare->setCurrentIndex(0); break;
    case Qt::Key_B:
        if (!shift) return QWidget::keyPressEvent(e);
        m_compare->setCurrentIndex(1);
        break;
    case Qt::Key_S: m_compare->setCurrentIndex(2); break;
    case Qt::Key_W: m_compare->setCurrentIndex(3); break;
    case Qt::Key_T: m_compare->setCurrentIndex(m_compare->currentIndex() == 0 ? 1 : 0); break;
    default: return QWidget::keyPressEvent(e);
    }
    e->accept();
}

void ProjectView::openInput() {
    m_reader.reset();
    m_source.reset();
    m_inputError.clear();
    m_shownFrame = -1;
    const QString path = m_project->inputPath();
    if (path.isEmpty()) {
        m_inputError = "The document has no input (/input/path).";
    } else {
        auto src = openFrameSource(path.toStdString());
        if (src) m_source = std::move(*src);
        else m_inputError = QString::fromStdString(src.error().message);
    }
    if (!m_source) {
        m_viewport->setImage(Viewport::A, nullptr);
        m_viewport->setPlaceholder(Viewport::A, m_inputError);
        m_info->setText("<b>Input</b><br>" + m_inputError.toHtmlEscaped());
        m_timeline->setClip(1, 0);
        m_timeline->setVisible(m_page.video);
        return;
    }
    const SourceInfo& info = m_source->info();
    m_info->setText(QString("<b>Input</b> %1<br>%2 × %3, %4 frame%5%6<br>%7, read as %8<br>%9")
                        .arg(QFileInfo(path).fileName().toHtmlEscaped())
                        .arg(info.width).arg(info.height).arg(info.frameCount).arg(info.frameCount == 1 ? "" : "s")
                        .arg(info.fps > 0 ? QString(", %1 fps").arg(info.fps, 0, 'g', 5) : QString())
                        .arg(QString::fromStdString(info.description).toHtmlEscaped())
                        .arg(QString::fromStdString(colorSpaceName(m_project->inputColorSpace())))
                        .arg(canRender() ? "<b>Render</b> the " + m_project->mode() + " engine, in B: " +
                                               (m_page.video && info.frameCount > 1 && !rendersStill() ? "the timeline's frame" : "the document's still")
                                         : "<b>Render</b> the " + m_project->mode() + " engine is not in this build yet"));
    // An image sequence states no rate; the project may (a high-frame-rate source's, an output's).
    double fps = info.fps;
    if (fps <= 0)
        for (const char* pointer : {"/source/fps", "/fps", "/output/fps"})
            if (const auto v = m_project->value(pointer); v.is_number() && v.get<double>() > 0) {
                fps = v.get<double>();
                break;
            }
    m_timeline->setClip(info.frameCount, fps);
    m_timeline->setVisible(m_page.video || info.frameCount > 1);
    m_inputClip = {info.frameCount, fps};
    m_timelineClip = m_inputClip;
    fitTimelineToOutput();
    m_reader.reset();
    if (info.frameCount > 1) {
        // Clips decode on the reader thread; a still is read here once.
        m_reader = std::make_unique<FrameReader>(path, m_project->inputColorSpace(), info.frameCount);
        connect(m_reader.get(), &FrameReader::frameReady, this, [this](int frame, FramePtr image) {
            m_shownFrame = frame;
            m_viewport->setImage(Viewport::A, image, QString("A · input · frame %1").arg(frame));
        });
        connect(m_reader.get(), &FrameReader::failed, this, [this](int, const QString& message) { emit errorRaised(message); });
    }
    showFrame(m_timeline->frame());
}

void ProjectView::showFrame(int timelineFrame) {
    if (!m_source) return;
    // The input frame at the timeline's frame (an output timeline shows each output frame's).
    int frame = timelineFrame;
    if (const editing::OutputTimeline* ot = outputTimeline()) {
        const double t = m_session->itemTimeOf(timelineFrame);
        frame = ot->inputFrameOf ? ot->inputFrameOf(m_project->root(), t) : int(std::lround(t));
        frame = std::clamp(frame, 0, std::max(0, m_inputClip.first - 1));
    }
    if (m_reader) return m_reader->request(frame, m_timeline->playSpeed());
    const ColorSpace cs = m_project->inputColorSpace();
    auto f = linearFrame(*m_source, frame, cs, PixelType::Float);
    if (!f) {
        emit errorRaised(QString::fromStdString(f.error().message));
        return;
    }
    m_shownFrame = frame;
    m_viewport->setImage(Viewport::A, *f, QString("A · input · frame %1").arg(frame));
}

void ProjectView::documentChanged(const QString& pointer) {
    if (pointer.isEmpty() || pointer.startsWith("/input")) openInput();
    else fitTimelineToOutput();
    m_stillPreview = false;  // the edit may have given the document a clip output
    if (canRender()) schedulePreview();
}

void ProjectView::fitTimelineToOutput() {
    // A document whose output is a clip of its own (an animation) puts its frames on the timeline.
    const editing::EditorSpec* spec = m_session ? m_session->spec() : nullptr;
    std::pair<int, double> clip = m_inputClip;
    if (spec && spec->outputClip)
        if (auto own = spec->outputClip(m_project->root())) clip = *own;
    if (const editing::OutputTimeline* ot = outputTimeline()) {
        const nlohmann::json& root = m_project->root();
        if (m_timelineShowsOutput) {
            clip = ot->clip(root, m_inputClip.first, m_inputClip.second);
            clip.first = std::max(1, clip.first);
        }
        setTimeMap(clip.first);
    }
    if (clip == m_timelineClip) return;
    m_timelineClip = clip;
    m_timeline->setClip(clip.first, clip.second);
    m_timeline->setVisible(m_page.video || clip.first > 1);
}

const editing::OutputTimeline* ProjectView::outputTimeline() const {
    const editing::EditorSpec* spec = m_session ? m_session->spec() : nullptr;
    return spec && spec->outputTimeline ? &*spec->outputTimeline : nullptr;
}

void ProjectView::setTimeMap(int timelineFrames) {
    const editing::OutputTimeline* ot = outputTimeline();
    // The items' time of a timeline frame (fractional frames between two output frames' times),
    // read from the document as it is now; and back, by bisection (the map increases).
    auto itemTime = [this, ot](double f) {
        const nlohmann::json& root = m_project->root();
        auto at = [&](int i) {
            if (m_timelineShowsOutput) return ot->itemTime(root, i);
            return ot->itemTimeOfInput ? ot->itemTimeOfInput(root, i) : double(i);
        };
        const int i = int(std::floor(f));
        const double a = at(i);
        return f == i ? a : a + (f - i) * (at(i + 1) - a);
    };
    auto timelineFrame = [itemTime, timelineFrames](double t) {
        double lo = -1, hi = std::max(1, timelineFrames);
        if (itemTime(lo) >= t) return lo;
        if (itemTime(hi) <= t) return hi;
        for (int k = 0; k < 40; ++k) {
            const double mid = (lo + hi) / 2;
            (itemTime(mid) < t ? lo : hi) = mid;
        }
        return (lo + hi) / 2;
    };
    m_session->setTimeMap(itemTime, timelineFrame);
    m_session->setFrame(itemTime(m_timeline->frame()));
}

void ProjectView::setTimelineShowsOutput(bool on) {
    if (on == m_timelineShowsOutput) return;
    // The same moment stays on screen: the frame nearest the items' time now.
    const double t = m_session->frame();
    m_timelineShowsOutput = on;
    m_timelineClip = {-1, 0.0};
    fitTimelineToOutput();
    m_timeline->setFrame(int(std::lround(std::clamp(m_session->timelineFrameOf(t), 0.0, double(m_timeline->frameCount() - 1)))));
    showFrame(m_timeline->frame());
    if (canRender()) schedulePreview();
}

nlohmann::json ProjectView::previewRoot() const {
    nlohmann::json root = m_session->previewRoot();  // hidden items are not rendered
    if (const auto edit = m_tools->liveEdit()) {
        // The edit the gesture would make (a drag in time), applied as it will be.
        for (const auto& [pointer, value] : edit->values) root[nlohmann::json::json_pointer(pointer)] = value;
        return root;
    }
    const auto live = m_tools->liveItem();
    const editing::ItemKind* kind = live ? m_session->kind(live->kind) : nullptr;
    if (!kind) return root;
    // The item being drawn, at the end of its list, as it will be added.
    const nlohmann::json::json_pointer list(editing::listPointer(*kind));
    if (!root.contains(list) || root[list].is_null()) root[list] = nlohmann::json::array();
    if (root[list].is_array()) root[list].push_back(live->item);
    return root;
}

void ProjectView::schedulePreview() {
    m_fullSizeNext = false;  // a new state: its proxy first
    m_renderSoon.start();
}

bool ProjectView::rendersStill() const {
    const ModeInfo* mode = findMode(m_project->mode().toStdString());
    return mode && mode->stillOutput && mode->stillOutput(m_project->loaded());
}

bool ProjectView::previewsTimelineFrame() const {
    return m_page.video && m_timeline->frameCount() > 1 && !m_stillPreview && !rendersStill();
}

bool ProjectView::canRender() const { return findMode(m_project->mode().toStdString()) != nullptr; }

QString ProjectView::previewPath() const {
    QString folder;
    if (m_project->path().isEmpty()) folder = QStandardPaths::writableLocation(QStandardPaths::CacheLocation) + "/preview";
    else folder = QFileInfo(m_project->path()).absolutePath() + "/.timelight-cache/preview";
    QDir().mkpath(folder);
    const QString id = QCryptographicHash::hash((m_project->path().isEmpty() ? m_project->displayName() : m_project->path()).toUtf8(),
                                                QCryptographicHash::Sha1).toHex().left(12);
    return folder + "/" + QFileInfo(m_project->displayName()).completeBaseName() + "-" + id + ".exr";
}

bool ProjectView::renderPreview() {
    const ModeInfo* mode = findMode(m_project->mode().toStdString());
    if (!mode) return false;
    if (m_jobs->isRunning()) {
        // One job at a time: a preview of an older document is not worth finishing; it stops at
        // its next progress step, and this request runs when the worker frees.
        // An incremental update is not: it is short, and cancelling each one while the brush
        // moves would show nothing until the mouse is released.
        // During playback neither: a frame B is rendering is shown when done (the frames played
        // meanwhile are dropped), else a B slower than a frame would never show one.
        if (m_previewPending && !m_previewQueued && !m_updatingIncrementally && !m_timeline->isPlaying()) {
            m_jobs->cancel();
            ++m_cancelledPreviews;
        }
        // During playback a frame B could not render in time is dropped, and B says so.
        if (m_timeline->isPlaying() && previewsTimelineFrame()) ++m_droppedPreviewFrames;
        m_previewQueued = true;
        m_viewport->setImageLabel(Viewport::B, "B · rendering…");
        return false;
    }
    m_previewQueued = false;
    m_previewPending = true;
    LoadedDocument doc = m_project->loaded();
    doc.root = previewRoot();
    m_lastPreviewRoot = doc.root;
    // A clip page renders the output frame at the timeline's frame (a one-frame chunk of an image
    // sequence, bit-identical to that frame of a full render); a document whose output is a
    // still (or that has fewer output frames) renders its still.
    const bool atFrame = previewsTimelineFrame();
    int frame = m_timeline->frame();
    if (const editing::OutputTimeline* ot = outputTimeline(); ot && atFrame && !m_timelineShowsOutput && ot->rootAtTime) {
        // The timeline walks the input: the output as it would be at this input frame.
        doc.root = ot->rootAtTime(doc.root, m_session->frame());
        frame = 0;
    }
    const std::string gpu = Preferences::load().gpuChoice();
    // The full size that follows a proxy keeps the proxy's label ("… rendering the full size").
    if (!(m_fullSizeNext && m_lastPreview == "proxy")) m_viewport->setImageLabel(Viewport::B, "B · rendering…");
    m_updatingIncrementally = mode->incrementalPreview && !atFrame && rendersStill();
    if (m_updatingIncrementally) return updateIncrementally(*mode, doc, gpu);
    if (const editing::EditorSpec* spec = m_session->spec(); atFrame && spec && spec->frameRenderer)
        return renderWithFrameRenderer(*spec, doc, frame, gpu);
    m_viewport->setPlaceholder(Viewport::B, "Rendering…");
    // After an edit a proxy first (the mode's reduced size), then the full size replaces it.
    const bool proxy = mode->proxyScale > 0 && mode->proxyScale < 1 && !m_fullSizeNext && !m_timeline->isPlaying();
    const double scale = proxy ? mode->proxyScale : 1.0;
    m_fullSizeNext = false;
    const QString base = previewPath();
    const QString pattern = base.left(base.size() - 4) + ".%06d.exr";
    const QString out = atFrame ? QString(pattern).replace("%06d", QString("%1").arg(frame, 6, 10, QChar('0'))) : base;
    return m_jobs->start(proxy ? "Rendering the preview (proxy)" : "Rendering the preview",
                         [mode, doc, target = atFrame ? pattern : base, atFrame, frame, gpu, scale](Progress& p) -> Status {
        RenderOptions o;
        o.quiet = true;
        o.gpu = gpu;
        o.scale = scale;
        if (atFrame) o.frames = FrameRange{frame, frame};
        return mode->render(RenderJob{doc, target.toStdString(), o}, p);
    }, [self = QPointer<ProjectView>(this), this, out, atFrame, frame, proxy, scale](const Status& s) {
        if (!self) return;
        m_previewPending = false;
        if (!s) {
            if (s.error().kind == ErrorKind::Cancelled) return;
            if (proxy) {
                // The full size says what is wrong (a proxy may fail where it would not).
                m_fullSizeNext = true;
                m_renderSoon.start();
                return;
            }
            if (atFrame && s.error().kind == ErrorKind::Usage) {
                // The render has no such output frame (fewer output than input frames): its still.
                m_stillPreview = true;
                m_renderSoon.start();
                return;
            }
            m_viewport->setImage(Viewport::B, nullptr);
            m_viewport->setPlaceholder(Viewport::B, "The render failed: " + QString::fromStdString(s.error().message));
            return;
        }
        auto img = readImage(out.toStdString());
        if (atFrame) QFile::remove(out);  // one file per frame asked for: none is kept
        if (!img) {
            m_viewport->setPlaceholder(Viewport::B, QString::fromStdString(img.error().message));
            return;
        }
        Image lin = toLinearFloat(img->view(), ColorSpace::linear());
        if (proxy) {
            // Shown at the full size, so the overlay and the readout keep their coordinates.
            const QSize full = m_source ? QSize(m_source->info().width, m_source->info().height)
                                        : QSize(int(std::lround(lin.width() / scale)), int(std::lround(lin.height() / scale)));
            lin = resized(lin.view(), full.width(), full.height(), Resample::Linear);
            ++m_proxyPreviews;
            m_lastPreview = "proxy";
            m_viewport->setImage(Viewport::B, std::make_shared<const Image>(std::move(lin)),
                                 QString("B · proxy at %1 % · rendering the full size…").arg(scale * 100, 0, 'f', 0));
            if (!m_previewQueued) {
                m_fullSizeNext = true;
                m_renderSoon.start();
            }
            return;
        }
        m_lastPreview = "full";
        m_viewport->setImage(Viewport::B, std::make_shared<const Image>(std::move(lin)),
                             m_previewQueued ? "B · rendering…"
                             : atFrame       ? QString("B · render · %1 · frame %2%3").arg(m_project->mode()).arg(frame)
                                                   .arg(m_timeline->isPlaying() && m_droppedPreviewFrames > 0
                                                            ? QString(" · slower than playback: %1 frames dropped").arg(m_droppedPreviewFrames)
                                                            : QString())
                                             : "B · render · " + m_project->mode());
        ++m_shownPreviews;
        m_strips->refresh();  // what the render made (masks) may show there
    });
}

bool ProjectView::previewFailed(const Status& s) {
    m_previewPending = false;
    if (s) return false;
    if (s.error().kind != ErrorKind::Cancelled) {
        m_viewport->setImage(Viewport::B, nullptr);
        m_viewport->setPlaceholder(Viewport::B, "The render failed: " + QString::fromStdString(s.error().message));
    }
    return true;
}

bool ProjectView::renderWithFrameRenderer(const editing::EditorSpec& spec, const LoadedDocument& doc, int frame, const std::string& gpu) {
    if (!m_frameRenderer) m_frameRenderer = std::shared_ptr<editing::FrameRenderer>(spec.frameRenderer());
    auto result = std::make_shared<Image>();
    // The renderer is used on the worker alone while the job runs; the job holds it.
    const bool quick = m_quickPreview || m_timeline->isPlaying();
    m_lastFrameQuick = quick;
    return m_jobs->start("Rendering the frame", [renderer = m_frameRenderer, doc, frame, gpu, result, quick](Progress& p) -> Status {
        RenderOptions o;
        o.quiet = true;
        o.gpu = gpu;
        auto img = quick ? renderer->renderQuick(doc, frame, o, p) : renderer->render(doc, frame, o, p);
        if (!img) return img.error();
        // What an EXR output of the render holds (half floats), as a one-frame render showed it.
        *result = convert(convert(img->view(), PixelType::Half).view(), PixelType::Float);
        return {};
    }, [self = QPointer<ProjectView>(this), this, result, frame](const Status& s) {
        if (!self || previewFailed(s)) return;
        m_lastPreview = (m_lastFrameQuick ? "quick frame: " : "frame: ") + QString::fromStdString(m_frameRenderer->lastUpdate());
        const QString at = m_timelineShowsOutput || !outputTimeline() ? QString("frame %1").arg(frame)
                                                                      : QString("at input frame %1").arg(m_session->frame());
        m_viewport->setImage(Viewport::B, std::make_shared<const Image>(std::move(*result)),
                             m_previewQueued ? "B · rendering…"
                                             : QString("B · render · %1 · %2%3").arg(m_project->mode(), at)
                                                   .arg(m_timeline->isPlaying() && m_droppedPreviewFrames > 0
                                                            ? QString(" · slower than playback: %1 frames dropped").arg(m_droppedPreviewFrames)
                                                            : QString()));
        ++m_shownPreviews;
        m_strips->refresh();  // what the render made (masks) may show there
    });
}

bool ProjectView::updateIncrementally(const ModeInfo& mode, const LoadedDocument& doc, const std::string& gpu) {
    if (!m_incremental) m_incremental = std::shared_ptr<IncrementalPreview>(mode.incrementalPreview());
    auto result = std::make_shared<Image>();
    // The preview object is used on the worker alone while the job runs; the job holds it, so a
    // page closed meanwhile does not pull it away.
    return m_jobs->start("Updating the preview", [preview = m_incremental, doc, gpu, result](Progress& p) -> Status {
        RenderOptions o;
        o.quiet = true;
        o.gpu = gpu;
        auto img = preview->update(doc, o, p);
        if (!img) return img.error();
        *result = std::move(*img);
        return {};
    }, [self = QPointer<ProjectView>(this), this, result](const Status& s) {
        if (!self || previewFailed(s)) return;
        m_lastPreview = "incremental: " + QString::fromStdString(m_incremental->lastUpdate());
        m_viewport->setImage(Viewport::B, std::make_shared<const Image>(std::move(*result)),
                             m_previewQueued ? "B · rendering…" : "B · render · " + m_project->mode());
        ++m_shownPreviews;
        m_strips->refresh();  // what the render made (masks) may show there
    });
}

bool ProjectView::renderTo(const QString& output, std::function<void(const Status&)> done) {
    const ModeInfo* mode = findMode(m_project->mode().toStdString());
    if (!mode || m_jobs->isRunning()) return false;
    const LoadedDocument doc = m_project->loaded();
    const std::string gpu = Preferences::load().gpuChoice();
    return m_jobs->start("Rendering " + QFileInfo(output).fileName(), [mode, doc, output, gpu](Progress& p) -> Status {
        // As on the command line: never over the project, its media or a frame of its sequence.
        if (Status spare = checkOutputSparesInputs(doc, output.toStdString()); !spare) return spare;
        RenderOptions o;
        o.quiet = true;
        o.gpu = gpu;
        return mode->render(RenderJob{doc, output.toStdString(), o}, p);
    }, [self = QPointer<ProjectView>(this), this, done](const Status& s) {
        if (self && !s && s.error().kind != ErrorKind::Cancelled) emit errorRaised(QString::fromStdString(s.error().message));
        if (done) done(s);
    });
}

}  // namespace tl::app
