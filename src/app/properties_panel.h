#pragma once
// The properties panel of a page until its mode's editor lands: a generic editor over the
// document's JSON fields (numbers, switches, text, lists of numbers, nested objects such as the
// input), each edit pushed on the project's undo stack as a SetFieldCommand. Stepping or typing
// in one field is one undo step (the commands of one gesture merge).
#include <QWidget>

#include <nlohmann/json.hpp>

#include <map>
#include <string>

class QFormLayout;
class QVBoxLayout;

namespace tl::app {

class Project;

class PropertiesPanel : public QWidget {
    Q_OBJECT
public:
    explicit PropertiesPanel(Project* project, QWidget* parent = nullptr);
    /// The editor widget of a field (for tests and editors): "/window", "/input/path".
    QWidget* editorFor(const std::string& pointer) const;

private:
    void rebuild();
    void addFields(QFormLayout* form, const std::string& prefix, const nlohmann::json& object);
    QWidget* makeEditor(const std::string& pointer, const nlohmann::json& value);
    void refresh(const std::string& pointer);
    void push(const std::string& pointer, const nlohmann::json& after, int gesture);

    Project* m_project;
    QVBoxLayout* m_layout;
    QWidget* m_body = nullptr;
    std::map<std::string, QWidget*> m_editors;
};

}  // namespace tl::app
