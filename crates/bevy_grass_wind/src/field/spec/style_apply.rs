//! A field's style applied: when its [`FieldStyleHandle`] is set, loads or changes, the
//! style dresses the field (under a [`FieldQuality`], the field's own values, which the
//! tier then scales); a style that fails is reported on the field.

use bevy::asset::AssetLoadFailedEvent;
use bevy::prelude::*;

use crate::field::component::GrassField;
use crate::field::quality::{FieldQuality, QualityBase};
use crate::field::style::{FieldStyle, FieldStyleError, FieldStyleHandle};

/// The styled fields, with their quality tier where they have one.
type StyledFields<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        Ref<'static, FieldStyleHandle>,
        &'static mut GrassField,
        Option<(&'static FieldQuality, &'static mut QualityBase)>,
    ),
>;

/// Applies each field's style when it is set, loads or changes; keeps a load error on
/// the field and leaves its settings as they were.
pub(crate) fn apply_field_styles(
    mut commands: Commands,
    mut loaded: MessageReader<AssetEvent<FieldStyle>>,
    mut failed: MessageReader<AssetLoadFailedEvent<FieldStyle>>,
    styles: Res<Assets<FieldStyle>>,
    mut fields: StyledFields,
) {
    let changed: Vec<AssetId<FieldStyle>> = loaded
        .read()
        .filter_map(|e| match e {
            AssetEvent::LoadedWithDependencies { id } | AssetEvent::Modified { id } => Some(*id),
            _ => None,
        })
        .collect();
    let failed: Vec<(AssetId<FieldStyle>, String)> =
        failed.read().map(|f| (f.id, f.error.to_string())).collect();
    for (entity, style, mut field, mut quality) in &mut fields {
        let id = style.0.id();
        if let Some((_, error)) = failed.iter().rev().find(|(f, _)| *f == id) {
            warn!("field style not applied, the field's look kept: {error}");
            commands
                .entity(entity)
                .insert(FieldStyleError(error.clone()));
            continue;
        }
        if !(style.is_changed() || changed.contains(&id)) {
            continue;
        }
        let name = style
            .0
            .path()
            .map_or_else(|| "a style".to_owned(), |p| p.to_string());
        let Some(style) = styles.get(id) else {
            continue;
        };
        // Checked against the field it dresses (its chunks, its rectangle), not the
        // default one: a style that does not suit it leaves it as it was.
        // Under a quality tier, the style dresses the field's own values, and the tier
        // scales what it gives.
        let own = quality
            .as_ref()
            .map_or_else(|| field.clone(), |(_, base)| base.authored.clone());
        match style.dress(&own) {
            Ok(dressed) => {
                let dressed = match quality.as_mut() {
                    Some((tier, base)) => {
                        let want = tier.apply(&dressed);
                        base.authored = dressed;
                        base.applied = want.clone();
                        want
                    }
                    None => dressed,
                };
                if dressed != *field {
                    *field = dressed;
                }
                commands.entity(entity).remove::<FieldStyleError>();
            }
            Err(e) => {
                let error = format!("{name}: {e} on this field; its look is kept");
                warn!("field style not applied on {entity}: {error}");
                commands.entity(entity).insert(FieldStyleError(error));
            }
        }
    }
}
