#pragma once
// A mode's page in the main window: its open projects as tabs (each a ProjectView with its own
// undo stack), or, with none open, what the mode does and how to start.
#include <QWidget>

#include <memory>

class QStackedLayout;
class QTabWidget;

namespace tl::app {

class JobRunner;
class Project;
class ProjectView;
struct StudioMode;

class ModePage : public QWidget {
    Q_OBJECT
public:
    ModePage(const StudioMode& mode, JobRunner* jobs, QWidget* parent = nullptr);
    const StudioMode& mode() const { return m_mode; }

    ProjectView* addProject(std::unique_ptr<Project> project);
    ProjectView* currentView() const;
    QList<ProjectView*> views() const;
    /// Remove a view from the page and hand it to the caller (which deletes it).
    void removeView(ProjectView* view);
    void setCurrentView(ProjectView* view);

signals:
    void currentViewChanged(ProjectView* view);
    void closeRequested(ProjectView* view);
    void newRequested(const QString& mode);
    void openRequested();
    void errorRaised(const QString& message);

private:
    void updateTitle(ProjectView* view);
    const StudioMode& m_mode;
    JobRunner* m_jobs;
    QStackedLayout* m_stack;
    QTabWidget* m_tabs;
};

}  // namespace tl::app
