#include "app/main_window.h"

#include "app/editing/edit_model.h"
#include "app/editors/editors.h"

#include "app/shortcuts.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QDir>
#include <QDirIterator>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>

#include "app/editing/edit_session.h"
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QSettings>
#include <QStackedWidget>
#include <QStatusBar>
#include <QToolBar>
#include <QUndoGroup>

#include "app/job.h"
#include "app/mode_page.h"
#include "app/modes.h"
#include "app/preferences.h"
#include "app/project.h"
#include "app/project_view.h"
#include "app/timeline.h"
#include "app/viewport.h"

namespace tl::app {

namespace {
const char* kStyleSheet = R"(
QToolBar#modeBar { background: #262629; border: none; border-right: 1px solid #19191b; padding: 4px 2px; }
QToolBar#modeBar QToolButton { color: #b8b8bc; padding: 6px 4px; margin: 2px 3px; border-radius: 4px; min-width: 76px; }
QToolBar#modeBar QToolButton:checked { background: #3a4656; color: #ffffff; }
QToolBar#modeBar QToolButton:hover:!checked { background: #333338; }
QLabel#panelTitle { background: #323236; color: #c8c8cc; padding: 5px 2px; font-weight: bold; border-bottom: 1px solid #222225; }
QLabel#inputInfo { background: #29292c; color: #a8a8ae; border-top: 1px solid #222225; }
QWidget#viewerFooter { background: #262629; border-top: 1px solid #1c1c1e; }
QLabel#pixelReadout { color: #a8b4c0; }
QLabel#emptyTitle { font-size: 20pt; color: #d8d8dc; }
QLabel#emptySummary { color: #9a9aa0; }
QTabBar::tab { padding: 5px 14px; }
QGroupBox { border: 1px solid #3a3a3e; border-radius: 3px; margin-top: 10px; padding-top: 6px; }
QGroupBox::title { subcontrol-origin: margin; left: 8px; color: #b0b0b6; }
QStatusBar { background: #262629; color: #a0a0a6; }
)";
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setWindowTitle("timelight");
    setWindowIcon(QIcon(":/timelight/icons/timelight.svg"));
    setAcceptDrops(true);
    resize(1440, 860);
    qApp->setStyleSheet(kStyleSheet);

    m_prompts.recover = [this](const QString& project, const QString& autosave) {
        return QMessageBox::question(this, "Recover unsaved changes?",
                                     QString("timelight did not close cleanly while %1 had unsaved changes.\n\n"
                                             "Recover them from the autosave of %2?")
                                         .arg(QFileInfo(project).fileName(),
                                              QFileInfo(autosave).lastModified().toString("yyyy-MM-dd hh:mm:ss")),
                                     QMessageBox::Yes | QMessageBox::No, QMessageBox::Yes) == QMessageBox::Yes;
    };
    m_prompts.unsaved = [this](const QString& name) {
        auto b = QMessageBox::warning(this, "Unsaved changes", name + " has unsaved changes.",
                                      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
        return b == QMessageBox::Save ? Unsaved::Save : b == QMessageBox::Discard ? Unsaved::Discard : Unsaved::Cancel;
    };
    m_prompts.chooseMode = [this](const QString& media, const QStringList& modes) {
        QStringList titles;
        for (const QString& m : modes) titles << studioMode(m)->title;
        bool ok = false;
        QString t = QInputDialog::getItem(this, "Open " + QFileInfo(media).fileName(), "Open this clip in:", titles, 0, false, &ok);
        return ok ? modes[titles.indexOf(t)] : QString();
    };
    m_prompts.error = [this](const QString& message) { QMessageBox::critical(this, "timelight", message); };
    m_prompts.saveFileName = [this](const QString& title, const QString& proposed, const QString& filter) {
        return QFileDialog::getSaveFileName(this, title, proposed, filter);
    };
    m_prompts.openFileName = [this](const QString& title, const QString& filter) {
        return QFileDialog::getOpenFileName(this, title, QString(), filter);
    };
    m_prompts.chooseItem = [this](const QString& title, const QStringList& items) {
        bool ok = false;
        const QString item = QInputDialog::getItem(this, "timelight", title, items, 0, false, &ok);
        return ok ? int(items.indexOf(item)) : -1;
    };

    m_jobs = new JobRunner(this);
    m_undoGroup = new QUndoGroup(this);

    auto* modeBar = new QToolBar("Modes");
    modeBar->setObjectName("modeBar");
    modeBar->setMovable(false);
    modeBar->setFloatable(false);
    modeBar->setIconSize(QSize(30, 30));
    modeBar->setToolButtonStyle(Qt::ToolButtonTextUnderIcon);
    addToolBar(Qt::LeftToolBarArea, modeBar);
    m_modeActions = new QActionGroup(this);
    m_pages = new QStackedWidget;
    int index = 0;
    for (const StudioMode& m : studioModes()) {
        auto* page = new ModePage(m, m_jobs);
        m_pageList << page;
        m_pages->addWidget(page);
        QAction* a = modeBar->addAction(QIcon(m.icon), m.title);
        a->setCheckable(true);
        a->setData(m.id);
        a->setShortcut(QKeySequence(QString("Ctrl+%1").arg(++index)));
        a->setToolTip(m.title + " (" + a->shortcut().toString() + ")\n" + m.summary);
        m_modeActions->addAction(a);
        connect(a, &QAction::triggered, this, [this, id = m.id] { showPage(id); });
        connect(page, &ModePage::currentViewChanged, this, &MainWindow::currentViewChanged);
        connect(page, &ModePage::closeRequested, this, &MainWindow::closeProject);
        connect(page, &ModePage::newRequested, this, &MainWindow::newFromDialog);
        connect(page, &ModePage::openRequested, this, &MainWindow::openFromDialog);
        connect(page, &ModePage::errorRaised, this, &MainWindow::showError);
    }
    setCentralWidget(m_pages);

    m_jobBar = new JobBar(m_jobs);
    statusBar()->addPermanentWidget(m_jobBar);
    connect(m_jobs, &JobRunner::finished, this, [this](const QString& title, bool ok, bool cancelled, const QString&) {
        statusBar()->showMessage(title + (ok ? ": done" : cancelled ? ": cancelled" : ": failed"), 4000);
    });

    buildMenus();
    showPage("shutter");

    connect(&m_autosave, &QTimer::timeout, this, &MainWindow::autosaveNow);
    const Preferences prefs = Preferences::load();
    if (prefs.autosaveSeconds > 0) m_autosave.start(prefs.autosaveSeconds * 1000);
    QTimer::singleShot(0, this, &MainWindow::offerOrphanedAutosaves);
}

MainWindow::~MainWindow() {
    // Jobs hold documents and call back into views: stop them before the pages go.
    m_jobs->cancel();
    m_jobs->wait(30000);
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu("&File");
    QMenu* newMenu = file->addMenu("&New");
    for (const StudioMode& m : studioModes())
        newMenu->addAction(QIcon(m.icon), m.title + " project…", this, [this, id = m.id] { newFromDialog(id); });
    file->addAction("&Open…", QKeySequence::Open, this, &MainWindow::openFromDialog);
    m_recentMenu = file->addMenu("Open &Recent");
    rebuildRecentMenu();
    file->addSeparator();
    file->addAction("&Save", QKeySequence::Save, this, [this] { if (currentView()) save(currentView()); });
    // Not QKeySequence::SaveAs: it is empty outside GNOME and macOS (plain X11, KDE).
    file->addAction("Save &As…", QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S), this, &MainWindow::saveAsFromDialog);
    file->addAction("Render to &File…", QKeySequence("Ctrl+Shift+R"), this, &MainWindow::renderToFileFromDialog);
    file->addAction("&Import…", QKeySequence("Ctrl+I"), this, [this] { importIntoCurrent(); });
    file->addAction("&Close", QKeySequence::Close, this, [this] { if (currentView()) closeProject(currentView()); });
    file->addSeparator();
    file->addAction("&Preferences…", QKeySequence::Preferences, this, &MainWindow::showPreferences);
    file->addSeparator();
    file->addAction("&Quit", QKeySequence::Quit, this, &QWidget::close);

    QMenu* edit = menuBar()->addMenu("&Edit");
    QAction* undo = m_undoGroup->createUndoAction(this, "&Undo");
    undo->setShortcut(QKeySequence::Undo);
    QAction* redo = m_undoGroup->createRedoAction(this, "&Redo");
    redo->setShortcut(QKeySequence::Redo);
    edit->addAction(undo);
    edit->addAction(redo);

    QMenu* view = menuBar()->addMenu("&View");
    for (QAction* a : m_modeActions->actions()) view->addAction(a);

    QMenu* help = menuBar()->addMenu("&Help");
    help->addAction("&Keyboard Shortcuts", QKeySequence::HelpContents, this, &MainWindow::showShortcuts);
    help->addAction("&About timelight", this, [this] {
        QMessageBox::about(this, "About timelight",
                           QString("<b>timelight %1</b><p>Exposure decisions in post-production: light painting, "
                                   "motion blur, shutter functions and retiming.</p><p>GPL-3.0-or-later.</p>")
                               .arg(TL_VERSION));
    });
}

ModePage* MainWindow::page(const QString& mode) const {
    for (ModePage* p : m_pageList)
        if (p->mode().id == mode) return p;
    return nullptr;
}

ModePage* MainWindow::currentPage() const { return qobject_cast<ModePage*>(m_pages->currentWidget()); }

void MainWindow::showPage(const QString& mode) {
    ModePage* p = page(mode);
    if (!p) return;
    m_pages->setCurrentWidget(p);
    for (QAction* a : m_modeActions->actions()) a->setChecked(a->data().toString() == mode);
    currentViewChanged();
}

ProjectView* MainWindow::currentView() const { return currentPage() ? currentPage()->currentView() : nullptr; }

QList<ProjectView*> MainWindow::allViews() const {
    QList<ProjectView*> out;
    for (ModePage* p : m_pageList) out += p->views();
    return out;
}

void MainWindow::currentViewChanged() {
    ProjectView* v = currentView();
    m_undoGroup->setActiveStack(v ? v->project()->undoStack() : nullptr);
    setWindowTitle(v ? v->project()->displayName() + " — timelight" : "timelight");
}

void MainWindow::showError(const QString& message) {
    statusBar()->showMessage(message, 8000);
    m_prompts.error(message);
}

ProjectView* MainWindow::place(std::unique_ptr<Project> project) {
    const QString pageId = pageForDocumentMode(project->mode());
    ModePage* p = page(pageId);
    if (!p) {
        showError(QString("\"%1\": its mode \"%2\" has no page in this studio (it has: lightpaint, motionblur, shutter, retime, and mix on the shutter page).")
                      .arg(QFileInfo(project->path()).fileName(), project->mode()));
        return nullptr;
    }
    m_undoGroup->addStack(project->undoStack());
    ProjectView* view = p->addProject(std::move(project));
    showPage(pageId);
    return view;
}

ProjectView* MainWindow::openFile(const QString& given) {
    const QString path = QFileInfo(given).absoluteFilePath();
    for (ProjectView* v : allViews()) {
        if (v->project()->path() == path) {
            showPage(pageForDocumentMode(v->project()->mode()));
            page(pageForDocumentMode(v->project()->mode()))->setCurrentView(v);
            return v;
        }
    }
    if (isProjectPath(path)) {
        auto project = Project::open(path);
        if (!project) {
            showError(QString::fromStdString(project.error().message));
            return nullptr;
        }
        const QString autosave = (*project)->autosavePath();
        if (QFileInfo::exists(autosave)) {
            if (m_prompts.recover(path, autosave)) {
                if (Status s = (*project)->recoverFrom(autosave); !s) showError(QString::fromStdString(s.error().message));
            } else {
                QFile::remove(autosave);
            }
        }
        addRecent(path);
        return place(std::move(*project));
    }
    const QStringList modes = modesForMedia(path);
    QString mode = modes.size() == 1 ? modes[0] : m_prompts.chooseMode(path, modes);
    if (mode.isEmpty()) return nullptr;
    addRecent(path);
    return newProject(mode, path);
}

ProjectView* MainWindow::newProject(const QString& mode, const QString& inputPath) {
    auto project = Project::create(mode, inputPath);
    editors::registerModeEditors();
    if (const editing::EditorSpec* spec = editing::editorSpec(mode); spec && spec->newDocumentQuestion) {
        // The mode asks what the file cannot say (how the clip was shot) before the page opens.
        const editing::NewDocumentQuestion& q = *spec->newDocumentQuestion;
        const std::string input = QFileInfo(inputPath).absoluteFilePath().toStdString();
        const int answer = m_prompts.chooseItem(q.title, q.answers(input));
        if (answer < 0) return nullptr;
        nlohmann::json root = project->root();
        q.apply(root, answer, input);
        for (auto it = root.begin(); it != root.end(); ++it)
            if (project->root().value(it.key(), nlohmann::json()) != it.value()) project->setValue("/" + it.key(), it.value());
        project->undoStack()->clear();
    }
    return place(std::move(project));
}

bool MainWindow::save(ProjectView* view, const QString& path) {
    Project* p = view->project();
    QString target = path.isEmpty() ? p->path() : path;
    if (target.isEmpty()) {
        target = m_prompts.saveFileName("Save " + p->displayName(), QDir::homePath() + "/" + p->mode() + ".json",
                                        "timelight projects (*.json)");
        if (target.isEmpty()) return false;
        if (QFileInfo(target).suffix().isEmpty()) target += ".json";
    }
    if (Status s = p->save(target); !s) {
        showError(QString::fromStdString(s.error().message));
        return false;
    }
    addRecent(p->path());
    statusBar()->showMessage("Saved " + p->path(), 4000);
    currentViewChanged();
    return true;
}

bool MainWindow::closeProject(ProjectView* view) {
    if (!view) return true;
    Project* p = view->project();
    if (p->isModified()) {
        Unsaved answer = m_prompts.unsaved(p->displayName());
        if (answer == Unsaved::Cancel) return false;
        if (answer == Unsaved::Save && !save(view)) return false;
    }
    p->removeAutosave();
    if (view->previewPending()) m_jobs->cancel();  // its preview is of no use any more
    if (const QString data = p->untitledDataFolder(); !data.isEmpty()) removeWhenIdle(data);
    m_undoGroup->removeStack(p->undoStack());
    for (ModePage* pg : m_pageList)
        if (pg->views().contains(view)) pg->removeView(view);
    view->deleteLater();
    currentViewChanged();
    return true;
}

void MainWindow::autosaveNow() {
    for (ProjectView* v : allViews()) {
        if (Status s = v->project()->autosave(); !s)
            statusBar()->showMessage("Autosave failed: " + QString::fromStdString(s.error().message), 8000);
    }
}

void MainWindow::offerOrphanedAutosaves() {
    // Untitled projects left behind by a crash.
    QDirIterator it(untitledAutosaveFolder(), {"untitled-*.json"}, QDir::Files);
    while (it.hasNext()) {
        const QString f = it.next();
        const QString id = QFileInfo(f).completeBaseName().mid(QStringLiteral("untitled-").size());
        if (!m_prompts.recover("an untitled project", f)) {
            QFile::remove(f);
            if (!id.isEmpty()) QDir(untitledDataFolder(id)).removeRecursively();
            continue;
        }
        auto doc = Project::open(f);
        if (!doc) {
            showError(QString::fromStdString(doc.error().message));
            continue;
        }
        // The same id: the project finds the derived data it had made (a prepared capture).
        auto project = Project::create((*doc)->mode(), (*doc)->inputPath(), id);
        if (Status s = project->recoverFrom(f); s) {
            QFile::remove(f);
            place(std::move(project));
        }
    }
}

void MainWindow::removeWhenIdle(const QString& folder) {
    auto remove = [folder] { QDir(folder).removeRecursively(); };
    if (m_jobs->isRunning()) {
        // A job (this project's cancelled preview, a render to a file) may still be writing there.
        connect(m_jobs, &JobRunner::finished, m_jobs, remove, Qt::SingleShotConnection);
    } else {
        remove();
    }
}

QStringList MainWindow::recentFiles() const { return QSettings().value("recent/files").toStringList(); }

void MainWindow::addRecent(const QString& path) {
    QStringList list = recentFiles();
    list.removeAll(path);
    list.prepend(path);
    while (list.size() > 12) list.removeLast();
    QSettings().setValue("recent/files", list);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
    if (!m_recentMenu) return;
    m_recentMenu->clear();
    const QStringList list = recentFiles();
    for (const QString& f : list) m_recentMenu->addAction(QFileInfo(f).fileName() + "   " + QFileInfo(f).absolutePath(), this, [this, f] { openFile(f); });
    if (list.isEmpty()) m_recentMenu->addAction("No recent files")->setEnabled(false);
    else {
        m_recentMenu->addSeparator();
        m_recentMenu->addAction("Clear", this, [this] { QSettings().remove("recent/files"); rebuildRecentMenu(); });
    }
}

namespace {
QString mediaFilter(bool video) {
    return video ? "Clips and sequences (*.mp4 *.mov *.mkv *.avi *.webm *.exr *.png *.tif *.tiff *.jpg *.dpx);;All files (*)"
                 : "Photos (*.png *.jpg *.jpeg *.tif *.tiff *.exr *.hdr);;All files (*)";
}
}  // namespace

namespace {
/// Whether Render to File should propose a movie: a project of a clip (its page works on clips,
/// or its input has several frames) renders one, unless its mode says this document renders a
/// still (a light painting without an animation: its long exposure).
bool rendersMovie(const ProjectView& v, const ModePage* page) {
    if (v.rendersStill()) return false;
    return (page && page->mode().video) || (v.source() && v.source()->info().frameCount > 1);
}
}  // namespace

void MainWindow::newFromDialog(const QString& mode) {
    const StudioMode* m = studioMode(mode);
    QString media = QFileDialog::getOpenFileName(this, "New " + m->title.toLower() + " project: choose its " + (m->video ? "clip" : "photo"),
                                                 QString(), mediaFilter(m->video));
    if (media.isEmpty()) return;
    newProject(mode, media);
}

void MainWindow::openFromDialog() {
    QString f = QFileDialog::getOpenFileName(this, "Open", QString(),
                                             "Projects, photos and clips (*.json *.png *.jpg *.jpeg *.tif *.tiff *.exr *.hdr *.mp4 *.mov *.mkv *.avi *.webm);;All files (*)");
    if (!f.isEmpty()) openFile(f);
}

void MainWindow::saveAsFromDialog() {
    ProjectView* v = currentView();
    if (!v) return;
    QString f = m_prompts.saveFileName("Save As", v->project()->path().isEmpty() ? QDir::homePath() : v->project()->path(),
                                       "timelight projects (*.json)");
    if (f.isEmpty()) return;
    if (QFileInfo(f).suffix().isEmpty()) f += ".json";
    save(v, f);
}

bool MainWindow::importIntoCurrent() {
    ProjectView* v = currentView();
    const editing::EditorSpec* spec = v ? v->session()->spec() : nullptr;
    if (!spec || spec->imports.empty()) {
        showError(v ? "The " + v->project()->mode() + " page has nothing to import." : "Open a project to import into.");
        return false;
    }
    int which = 0;
    if (spec->imports.size() > 1) {
        QStringList labels;
        for (const editing::ImportAction& i : spec->imports) labels << i.label;
        which = m_prompts.chooseItem("Import", labels);
        if (which < 0) return false;
    }
    const editing::ImportAction& action = spec->imports[std::size_t(which)];
    const QString file = m_prompts.openFileName("Import " + action.label.toLower(), action.filter);
    if (file.isEmpty()) return false;
    int choice = 0;
    if (!action.choices.isEmpty()) {
        choice = m_prompts.chooseItem(action.choiceTitle, action.choices);
        if (choice < 0) return false;
    }
    auto edit = action.apply(QFileInfo(file).absoluteFilePath().toStdString(), choice, v->project()->loaded());
    if (!edit) {
        showError(QString::fromStdString(edit.error().message));
        return false;
    }
    v->session()->apply(*edit);
    return true;
}

void MainWindow::renderToFileFromDialog() {
    ProjectView* v = currentView();
    if (!v) return;
    if (!v->canRender()) {
        showError("The " + v->project()->mode() + " engine is not in this build yet.");
        return;
    }
    if (m_jobs->isRunning()) {
        showError("Another job is running (" + m_jobs->title() + "); wait for it or cancel it first.");
        return;
    }
    const Preferences prefs = Preferences::load();
    const QString base = v->project()->path().isEmpty() ? QDir::homePath() + "/render" : v->project()->path().chopped(5);
    const bool movie = rendersMovie(*v, page(pageForDocumentMode(v->project()->mode())));
    const QString images = "Images (*.exr *.png *.tif *.jpg)", movies = "Movies (*.mp4 *.mov *.mkv)";
    QString f = m_prompts.saveFileName("Render to File", base + "." + (movie ? prefs.movieFormat : prefs.stillFormat),
                                       (movie ? movies + ";;" + images : images + ";;" + movies) + ";;Sequences (*)");
    if (f.isEmpty()) return;
    v->renderTo(f, [this, f](const Status& s) { if (s) statusBar()->showMessage("Wrote " + f, 6000); });
}

void MainWindow::showPreferences() {
    PreferencesDialog d(Preferences::load(), this);
    if (d.exec() != QDialog::Accepted) return;
    Preferences p = d.preferences();
    p.save();
    p.apply();
    if (p.autosaveSeconds > 0) m_autosave.start(p.autosaveSeconds * 1000);
    else m_autosave.stop();
}

void MainWindow::showShortcuts() { QMessageBox::information(this, "Keyboard shortcuts", shortcutsHtml()); }

void MainWindow::closeEvent(QCloseEvent* e) {
    for (ProjectView* v : allViews()) {
        if (!closeProject(v)) {
            e->ignore();
            return;
        }
    }
    m_jobs->cancel();
    e->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
    if (e->mimeData()->hasUrls()) e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
    for (const QUrl& u : e->mimeData()->urls())
        if (u.isLocalFile()) openFile(u.toLocalFile());
    e->acceptProposedAction();
}

}  // namespace tl::app
