#include "app/properties_panel.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QLineEdit>
#include <QSpinBox>
#include <QVBoxLayout>

#include <limits>

#include "app/commands/set_field.h"
#include "app/project.h"

namespace tl::app {

namespace {
QString title(const std::string& key) {
    QString t = QString::fromStdString(key).replace('_', ' ');
    if (!t.isEmpty()) t[0] = t[0].toUpper();
    return t;
}

QString numberList(const nlohmann::json& a) {
    QStringList parts;
    for (const auto& v : a) parts << QString::number(v.get<double>(), 'g', 7);
    return parts.join(", ");
}

bool isNumberList(const nlohmann::json& v) {
    if (!v.is_array()) return false;
    for (const auto& e : v)
        if (!e.is_number()) return false;
    return true;
}
}  // namespace

PropertiesPanel::PropertiesPanel(Project* project, QWidget* parent) : QWidget(parent), m_project(project) {
    m_layout = new QVBoxLayout(this);
    m_layout->setContentsMargins(8, 8, 8, 8);
    rebuild();
    connect(project, &Project::changed, this, [this](const QString& pointer) {
        if (pointer.isEmpty() || !m_editors.count(pointer.toStdString())) rebuild();
        else refresh(pointer.toStdString());
    });
}

QWidget* PropertiesPanel::editorFor(const std::string& pointer) const {
    auto it = m_editors.find(pointer);
    return it == m_editors.end() ? nullptr : it->second;
}

void PropertiesPanel::rebuild() {
    m_editors.clear();
    if (m_body) {  // may be running one of its editors' signals: delete it later
        m_body->hide();
        m_body->deleteLater();
    }
    m_body = new QWidget;
    auto* column = new QVBoxLayout(m_body);
    column->setContentsMargins(0, 0, 0, 0);
    auto* heading = new QLabel(QString("<b>%1</b> document").arg(m_project->mode()));
    column->addWidget(heading);
    auto* form = new QFormLayout;
    form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    column->addLayout(form);
    addFields(form, "", m_project->root());
    column->addStretch(1);
    m_layout->addWidget(m_body);
}

void PropertiesPanel::addFields(QFormLayout* form, const std::string& prefix, const nlohmann::json& object) {
    for (auto it = object.begin(); it != object.end(); ++it) {
        if (prefix.empty() && (it.key() == "timelight" || it.key() == "mode")) continue;
        const std::string pointer = prefix + "/" + it.key();
        if (it->is_object()) {
            auto* box = new QGroupBox(title(it.key()));
            auto* inner = new QFormLayout(box);
            inner->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
            addFields(inner, pointer, *it);
            form->addRow(box);
            continue;
        }
        if (QWidget* e = makeEditor(pointer, *it)) {
            m_editors[pointer] = e;
            form->addRow(title(it.key()), e);
        }
    }
}

QWidget* PropertiesPanel::makeEditor(const std::string& pointer, const nlohmann::json& value) {
    auto gesture = std::make_shared<int>(newGestureId());
    if (value.is_boolean()) {
        auto* c = new QCheckBox;
        c->setChecked(value.get<bool>());
        connect(c, &QCheckBox::toggled, this, [this, pointer](bool on) { push(pointer, on, 0); });
        return c;
    }
    if (value.is_number_integer()) {
        auto* s = new QSpinBox;
        s->setRange(-1000000000, 1000000000);
        s->setValue(value.get<int>());
        s->setAccelerated(true);
        connect(s, &QSpinBox::valueChanged, this, [this, pointer, gesture](int v) { push(pointer, v, *gesture); });
        connect(s, &QSpinBox::editingFinished, this, [gesture] { *gesture = newGestureId(); });
        return s;
    }
    if (value.is_number()) {
        auto* s = new QDoubleSpinBox;
        s->setRange(-1e9, 1e9);
        s->setDecimals(4);
        s->setSingleStep(0.1);
        s->setValue(value.get<double>());
        connect(s, &QDoubleSpinBox::valueChanged, this, [this, pointer, gesture](double v) { push(pointer, v, *gesture); });
        connect(s, &QDoubleSpinBox::editingFinished, this, [gesture] { *gesture = newGestureId(); });
        return s;
    }
    if (value.is_string() || value.is_null() || isNumberList(value)) {
        auto* e = new QLineEdit;
        const bool list = value.is_array();
        e->setText(list ? numberList(value) : value.is_string() ? QString::fromStdString(value.get<std::string>()) : "");
        if (value.is_null()) e->setPlaceholderText("default");
        connect(e, &QLineEdit::editingFinished, this, [this, e, pointer, list] {
            nlohmann::json after;
            const QString t = e->text().trimmed();
            if (list) {
                after = nlohmann::json::array();
                for (const QString& part : t.split(',', Qt::SkipEmptyParts)) {
                    bool ok = false;
                    double d = part.trimmed().toDouble(&ok);
                    if (!ok) {
                        e->setStyleSheet("border: 1px solid #d05050;");
                        e->setToolTip("'" + part.trimmed() + "' is not a number");
                        return;
                    }
                    after.push_back(d);
                }
            } else if (!t.isEmpty()) {
                bool ok = false;
                double d = t.toDouble(&ok);  // a null field (a defaulted number) takes a number
                after = m_project->value(pointer).is_null() && ok ? nlohmann::json(d) : nlohmann::json(t.toStdString());
            }
            e->setStyleSheet("");
            e->setToolTip("");
            if (after != m_project->value(pointer)) push(pointer, after, 0);
        });
        return e;
    }
    auto* l = new QLabel(QString::fromStdString(value.dump()).left(60));
    l->setToolTip("Edited by this mode's editor");
    return l;
}

void PropertiesPanel::refresh(const std::string& pointer) {
    QWidget* w = m_editors[pointer];
    const nlohmann::json v = m_project->value(pointer);
    QSignalBlocker block(w);
    if (auto* c = qobject_cast<QCheckBox*>(w); c && v.is_boolean()) c->setChecked(v.get<bool>());
    else if (auto* s = qobject_cast<QSpinBox*>(w); s && v.is_number()) s->setValue(v.get<int>());
    else if (auto* d = qobject_cast<QDoubleSpinBox*>(w); d && v.is_number()) d->setValue(v.get<double>());
    else if (auto* e = qobject_cast<QLineEdit*>(w))
        e->setText(v.is_array() ? numberList(v) : v.is_string() ? QString::fromStdString(v.get<std::string>()) : "");
    else rebuild();
}

void PropertiesPanel::push(const std::string& pointer, const nlohmann::json& after, int gesture) {
    m_project->undoStack()->push(new SetFieldCommand(m_project, pointer, m_project->value(pointer), after, gesture));
}

}  // namespace tl::app
