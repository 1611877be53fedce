#include "app/commands/set_field.h"

#include "app/project.h"

namespace tl::app {

SetFieldCommand::SetFieldCommand(Project* project, std::string pointer, nlohmann::json before, nlohmann::json after,
                                 int gesture)
    : m_project(project), m_pointer(std::move(pointer)), m_before(std::move(before)), m_after(std::move(after)),
      m_gesture(gesture) {
    QString field = QString::fromStdString(m_pointer.substr(1)).replace('/', '.');
    setText("Change " + field);
}

void SetFieldCommand::undo() { m_project->setValue(m_pointer, m_before); }
void SetFieldCommand::redo() { m_project->setValue(m_pointer, m_after); }

bool SetFieldCommand::mergeWith(const QUndoCommand* other) {
    auto* o = dynamic_cast<const SetFieldCommand*>(other);
    if (!o || o->m_gesture != m_gesture || o->m_pointer != m_pointer || o->m_project != m_project) return false;
    m_after = o->m_after;
    // A gesture that came back to where it began (a drag undone by Esc) is no step at all.
    if (m_after == m_before) setObsolete(true);
    return true;
}

int newGestureId() {
    static int next = 1;
    return next++;
}

}  // namespace tl::app
