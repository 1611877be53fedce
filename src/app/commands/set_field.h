#pragma once
// The one undo command of the generic properties editor: set the value at a JSON pointer of a
// project, holding the value before and after. Edits that share a gesture id (one slider drag,
// one spin box being stepped or typed into) merge into a single undo step.
#include <QUndoCommand>

#include <nlohmann/json.hpp>

namespace tl::app {

class Project;

class SetFieldCommand : public QUndoCommand {
public:
    /// gesture 0: never merges.
    SetFieldCommand(Project* project, std::string pointer, nlohmann::json before, nlohmann::json after,
                    int gesture = 0);
    void undo() override;
    void redo() override;
    int id() const override { return m_gesture ? kId : -1; }
    bool mergeWith(const QUndoCommand* other) override;

    const std::string& pointer() const { return m_pointer; }

private:
    static constexpr int kId = 0x7f1e1d;
    Project* m_project;
    std::string m_pointer;
    nlohmann::json m_before, m_after;
    int m_gesture;
};

/// A gesture id no other edit has used yet.
int newGestureId();

}  // namespace tl::app
