#include "app/mode_page.h"

#include <QHBoxLayout>
#include <QIcon>
#include <QLabel>
#include <QPushButton>
#include <QStackedLayout>
#include <QTabBar>
#include <QTabWidget>
#include <QVBoxLayout>

#include "app/modes.h"
#include "app/project.h"
#include "app/project_view.h"

namespace tl::app {

ModePage::ModePage(const StudioMode& mode, JobRunner* jobs, QWidget* parent)
    : QWidget(parent), m_mode(mode), m_jobs(jobs) {
    m_stack = new QStackedLayout(this);

    auto* empty = new QWidget;
    empty->setObjectName("emptyPage");
    auto* column = new QVBoxLayout(empty);
    column->addStretch(2);
    auto* icon = new QLabel;
    icon->setPixmap(QIcon(mode.icon).pixmap(72, 72));
    icon->setAlignment(Qt::AlignCenter);
    column->addWidget(icon);
    auto* title = new QLabel(mode.title);
    title->setObjectName("emptyTitle");
    title->setAlignment(Qt::AlignCenter);
    column->addWidget(title);
    // A photo mode takes one photo: a sequence is a clip, which opens on a clip page.
    auto* summary = new QLabel(mode.summary + "\n\n" +
                               (mode.video ? "Drop a project, a clip or an image sequence here, or:" : "Drop a project or a photo here, or:"));
    summary->setAlignment(Qt::AlignCenter);
    summary->setWordWrap(true);
    summary->setObjectName("emptySummary");
    column->addWidget(summary);
    auto* buttons = new QHBoxLayout;
    buttons->addStretch(1);
    auto* newButton = new QPushButton("New " + mode.title.toLower() + " project…");
    auto* openButton = new QPushButton("Open…");
    buttons->addWidget(newButton);
    buttons->addWidget(openButton);
    buttons->addStretch(1);
    column->addLayout(buttons);
    column->addStretch(3);
    connect(newButton, &QPushButton::clicked, this, [this] { emit newRequested(m_mode.id); });
    connect(openButton, &QPushButton::clicked, this, &ModePage::openRequested);
    m_stack->addWidget(empty);

    m_tabs = new QTabWidget;
    m_tabs->setDocumentMode(true);
    m_tabs->setTabsClosable(true);
    m_tabs->setMovable(true);
    connect(m_tabs, &QTabWidget::tabCloseRequested, this, [this](int i) {
        emit closeRequested(qobject_cast<ProjectView*>(m_tabs->widget(i)));
    });
    connect(m_tabs, &QTabWidget::currentChanged, this, [this] { emit currentViewChanged(currentView()); });
    m_stack->addWidget(m_tabs);
}

ProjectView* ModePage::addProject(std::unique_ptr<Project> project) {
    auto* view = new ProjectView(std::move(project), m_mode, m_jobs);
    connect(view, &ProjectView::titleChanged, this, [this, view] { updateTitle(view); });
    connect(view, &ProjectView::errorRaised, this, &ModePage::errorRaised);
    m_tabs->addTab(view, QString());
    updateTitle(view);
    m_tabs->setCurrentWidget(view);
    m_stack->setCurrentWidget(m_tabs);
    emit currentViewChanged(view);
    return view;
}

ProjectView* ModePage::currentView() const { return qobject_cast<ProjectView*>(m_tabs->currentWidget()); }

QList<ProjectView*> ModePage::views() const {
    QList<ProjectView*> out;
    for (int i = 0; i < m_tabs->count(); ++i) out << qobject_cast<ProjectView*>(m_tabs->widget(i));
    return out;
}

void ModePage::removeView(ProjectView* view) {
    int i = m_tabs->indexOf(view);
    if (i >= 0) m_tabs->removeTab(i);
    view->setParent(nullptr);
    if (m_tabs->count() == 0) m_stack->setCurrentIndex(0);
    emit currentViewChanged(currentView());
}

void ModePage::setCurrentView(ProjectView* view) { m_tabs->setCurrentWidget(view); }

void ModePage::updateTitle(ProjectView* view) {
    int i = m_tabs->indexOf(view);
    if (i < 0) return;
    Project* p = view->project();
    m_tabs->setTabText(i, p->displayName() + (p->isModified() ? " •" : ""));
    m_tabs->setTabToolTip(i, p->path().isEmpty() ? "Not saved yet" : p->path());
}

}  // namespace tl::app
