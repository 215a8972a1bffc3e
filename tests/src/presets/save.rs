//! Saving presets: atomic, and names that are not plain refused.

use super::*;

#[test]
fn saving_is_atomic_and_refuses_names_that_are_not_plain() {
    let dir = std::env::temp_dir().join(format!("grass-wind-save-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let gusty = GrassPreset::load_file(presets_dir().join("gusty.ron")).expect("gusty");
    let path = gusty.save(&dir, "mine.ron").expect("saved");
    assert_eq!(path, dir.join("mine.ron"));
    assert_eq!(GrassPreset::load_file(&path).expect("reads back"), gusty);
    // Saved over: the file is whole, and no temporary file is left.
    let calm = GrassPreset::load_file(presets_dir().join("calm.ron")).expect("calm");
    calm.save(&dir, "mine").expect("saved over");
    assert_eq!(GrassPreset::load_file(&path).expect("reads back"), calm);
    let names: Vec<String> = std::fs::read_dir(&dir)
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["mine.ron".to_owned()]);
    // Really atomic: a hard link to the target made before a save still reads the old
    // text after it, and the target is a new file (another inode), never rewritten in
    // place.
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        let link = dir.join("link-to-mine");
        std::fs::hard_link(&path, &link).expect("a hard link");
        let old_text = std::fs::read_to_string(&path).expect("the old text");
        let old_inode = std::fs::metadata(&path).expect("metadata").ino();
        gusty
            .save(&dir, "mine")
            .expect("saved over the link's file");
        assert_eq!(std::fs::read_to_string(&link).expect("the link"), old_text);
        assert_ne!(std::fs::metadata(&path).expect("metadata").ino(), old_inode);
        assert_eq!(GrassPreset::load_file(&path).expect("reads back"), gusty);
        std::fs::remove_file(&link).expect("the link removed");
        // A link planted where a guessable temporary name would be (the process id's)
        // points at a file of someone else's: the save neither opens nor follows it.
        let victim = dir.join("victim");
        std::fs::write(&victim, "not a preset").expect("written");
        let planted = dir.join(format!(".mine.ron.{}.tmp", std::process::id()));
        std::os::unix::fs::symlink(&victim, &planted).expect("a link");
        calm.save(&dir, "mine")
            .expect("saved beside the planted link");
        assert_eq!(
            std::fs::read_to_string(&victim).expect("the victim"),
            "not a preset"
        );
        assert_eq!(GrassPreset::load_file(&path).expect("reads back"), calm);
        std::fs::remove_file(&planted).expect("the link removed");
        std::fs::remove_file(&victim).expect("the victim removed");
    }
    // A write that fails (the target is a folder) leaves what was there and no
    // temporary file.
    std::fs::create_dir_all(dir.join("folder.ron")).expect("a folder");
    assert!(matches!(
        calm.save(&dir, "folder"),
        Err(PresetError::Io { .. })
    ));
    assert!(dir.join("folder.ron").is_dir());
    assert_eq!(std::fs::read_dir(&dir).expect("list").count(), 2);
    // Names that would write elsewhere, or nowhere, are refused before anything is
    // written.
    for name in [
        "",
        "  ",
        ".ron",
        "../up",
        "a/b",
        "a\\b",
        "..",
        ".hidden",
        "C:evil",
        "c:\\x",
        "x\u{0}y",
        &"n".repeat(101),
    ] {
        match calm.save(&dir, name) {
            Err(PresetError::Name { name: got, reason }) => {
                assert_eq!(got, name);
                assert!(!reason.is_empty());
            }
            other => panic!("{name:?}: {other:?}"),
        }
    }
    assert_eq!(std::fs::read_dir(&dir).expect("list").count(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}
