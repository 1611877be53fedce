#pragma once
// The studio's main window: the four mode pages (a mode bar on the left), the menus (File with
// New for each mode, Open, Open Recent, Save, Save As, Close, Preferences; Edit with Undo/Redo of
// the current project), drag and drop, the status bar with the job strip (progress, Cancel),
// autosave and crash recovery.
//
// Questions the window asks the user go through Prompts, so tests can answer them.
#include <QMainWindow>
#include <QTimer>

#include <functional>

class QActionGroup;
class QMenu;
class QStackedWidget;
class QUndoGroup;

namespace tl::app {

class JobBar;
class JobRunner;
class ModePage;
class Project;
class ProjectView;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    enum class Unsaved { Save, Discard, Cancel };
    struct Prompts {
        /// An autosave newer than the project was found: recover it?
        std::function<bool(const QString& project, const QString& autosave)> recover;
        /// A modified project is closing.
        std::function<Unsaved(const QString& name)> unsaved;
        /// A photo or clip fits several modes: which page (empty: cancel)?
        std::function<QString(const QString& media, const QStringList& modes)> chooseMode;
        /// An error for the user.
        std::function<void(const QString& message)> error;
        /// A file to write (Save, Save As, Render to File): `proposed` is the name the dialog
        /// offers, `filter` its file types; empty: cancelled.
        std::function<QString(const QString& title, const QString& proposed, const QString& filter)> saveFileName;
        /// A file to read (File › Import…); empty: cancelled.
        std::function<QString(const QString& title, const QString& filter)> openFileName;
        /// One of `items` (which import, which layer); −1: cancelled.
        std::function<int(const QString& title, const QStringList& items)> chooseItem;
    };

    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    Prompts& prompts() { return m_prompts; }

    /// Open a project (.json) on its mode's page, or a photo / clip / sequence as a new project
    /// of a mode that fits it. Returns the view, or null (the error was shown).
    ProjectView* openFile(const QString& path);
    /// A new untitled project of `mode` on an input file.
    ProjectView* newProject(const QString& mode, const QString& inputPath);
    /// File › Import…: one of the current page's imports (EditorSpec::imports) into its
    /// document, as one undo step. False when there is none, it was cancelled or it failed.
    bool importIntoCurrent();
    /// Save the current project (Save As when it has no file yet; `path` given: to that file).
    bool save(ProjectView* view, const QString& path = {});
    /// Close a project (asking about unsaved changes); false when the user cancelled.
    bool closeProject(ProjectView* view);

    ModePage* page(const QString& mode) const;
    ModePage* currentPage() const;
    void showPage(const QString& mode);
    ProjectView* currentView() const;
    QList<ProjectView*> allViews() const;
    JobRunner* jobs() const { return m_jobs; }
    JobBar* jobBar() const { return m_jobBar; }
    QUndoGroup* undoGroup() const { return m_undoGroup; }

    /// Autosave every modified project now (the timer calls this every interval).
    void autosaveNow();
    QStringList recentFiles() const;

protected:
    void closeEvent(QCloseEvent* e) override;
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;

private:
    void buildMenus();
    void addRecent(const QString& path);
    void rebuildRecentMenu();
    void newFromDialog(const QString& mode);
    void openFromDialog();
    void saveAsFromDialog();
    void renderToFileFromDialog();
    void showPreferences();
    void showShortcuts();
    void currentViewChanged();
    void showError(const QString& message);
    void offerOrphanedAutosaves();
    /// Remove a closed untitled project's derived data, once no job can be writing there.
    void removeWhenIdle(const QString& folder);
    ProjectView* place(std::unique_ptr<Project> project);

    Prompts m_prompts;
    QStackedWidget* m_pages;
    QActionGroup* m_modeActions;
    QList<ModePage*> m_pageList;
    JobRunner* m_jobs;
    JobBar* m_jobBar;
    QUndoGroup* m_undoGroup;
    QMenu* m_recentMenu = nullptr;
    QTimer m_autosave;
};

}  // namespace tl::app
