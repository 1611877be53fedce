#pragma once
// The inspector: the fields of the selected item, or of the document when nothing is selected,
// as the mode's field list declares them (core/document/schema.h: kind, default, range and
// description as a tooltip). Every field is listed, with its default where the file leaves it
// out. Widgets by kind: a switch, a slider with numeric entry for bounded numbers, a spin box,
// a combo box for choices and colour spaces, x/y boxes for points, a colour picker with the HDR
// intensity beside it for [r, g, b] colours (linear values), a text field; lists, tracks and
// shapes are edited on the canvas and the outliner, and say how many they hold. Every edit is an
// undo step (SetFieldCommand); stepping, typing or dragging in one field is one step.
#include <QWidget>

#include <nlohmann/json.hpp>

#include "app/editing/edit_model.h"
#include "core/keyframes/track.h"

#include <map>
#include <string>

class QFormLayout;
class QVBoxLayout;

namespace tl::app {
class Project;
}

namespace tl::app::editing {

class EditSession;

class Inspector : public QWidget {
    Q_OBJECT
public:
    Inspector(Project* project, EditSession* session, QWidget* parent = nullptr);
    /// The editor widget of a field by its document pointer ("/window", "/scribbles/0/width_px").
    QWidget* editorFor(const std::string& pointer) const;
    /// The JSON pointer of the object shown: "" for the document, else the selected item's.
    std::string shownPointer() const { return m_base; }

signals:
    /// An item action that works on the page's worker (ItemAction::job) was asked for.
    void jobRequested(const QString& actionId, const tl::app::editing::ItemRef& item);

private:
    void rebuild();
    void scheduleRebuild();
    bool refreshInPlace(const std::string& pointer);
    void addFields(QFormLayout* form, const std::string& prefix, const nlohmann::json& fields, int depth);
    QWidget* makeEditor(const std::string& pointer, const nlohmann::json& field);
    void push(const std::string& pointer, const nlohmann::json& after, int gesture);
    nlohmann::json valueOr(const std::string& pointer, const nlohmann::json& field) const;
    /// The keys of the track at `pointer`, or what the engines read when there is none.
    std::vector<tl::Key<float>> trackKeys(const std::string& pointer) const;

    Project* m_project;
    EditSession* m_session;
    nlohmann::json m_schema;
    QVBoxLayout* m_layout;
    QWidget* m_body = nullptr;
    std::string m_base;
    std::map<std::string, QWidget*> m_editors;
    bool m_pushing = false;
    bool m_rebuildQueued = false;
};

}  // namespace tl::app::editing
