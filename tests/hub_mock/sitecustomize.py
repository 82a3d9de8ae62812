"""Offline stand-in for the Hugging Face Hub's write API (tests only).

On ``PYTHONPATH`` with ``FAKE_HUB_DIR`` set, this replaces huggingface_hub's write calls (create_repo,
upload_folder, upload_file, branches and tags) and the model-card validation (a hard-coded network call) with
functions that copy into ``$FAKE_HUB_DIR/{models,datasets}/<repo_id>/`` and log every call to
``$FAKE_HUB_DIR/calls.jsonl``. Everything above the HTTP boundary (LeRobot's own push code) runs unchanged.
"""

import fnmatch
import json
import os
import shutil
from pathlib import Path


def _root(repo_id, repo_type):
    return Path(os.environ["FAKE_HUB_DIR"]) / f"{repo_type or 'model'}s" / repo_id


def _log(name, **kw):
    with open(Path(os.environ["FAKE_HUB_DIR"]) / "calls.jsonl", "a") as f:
        f.write(json.dumps({"call": name, **{k: str(v) for k, v in kw.items()}}) + "\n")


def _matches(rel, allow, ignore):
    def norm(p):
        return [p] if isinstance(p, str) else list(p or [])

    if allow and not any(fnmatch.fnmatch(rel, p) or fnmatch.fnmatch(Path(rel).name, p) for p in norm(allow)):
        return False
    return not any(fnmatch.fnmatch(rel, p) for p in norm(ignore))


def install():
    import huggingface_hub
    from huggingface_hub import HfApi, hf_api, repocard

    def create_repo(self, repo_id, *a, repo_type=None, **kw):
        _root(repo_id, repo_type).mkdir(parents=True, exist_ok=True)
        _log("create_repo", repo_id=repo_id, repo_type=repo_type, private=kw.get("private"))
        return hf_api.RepoUrl(f"https://huggingface.co/{repo_id}")

    def upload_folder(self, *a, repo_id, folder_path, path_in_repo=None, repo_type=None, **kw):
        dst = _root(repo_id, repo_type) / (path_in_repo or "")
        src = Path(folder_path)
        for f in src.rglob("*"):
            rel = f.relative_to(src).as_posix()
            if f.is_file() and _matches(rel, kw.get("allow_patterns"), kw.get("ignore_patterns")):
                (dst / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(f, dst / rel)
        _log("upload_folder", repo_id=repo_id, repo_type=repo_type, path_in_repo=path_in_repo)
        return hf_api.CommitInfo(
            commit_url=f"https://huggingface.co/{repo_id}/commit/0", commit_message="", commit_description="",
            oid="0" * 40, pr_url=None,
        )  # fmt: skip

    def upload_file(self, *a, path_or_fileobj, path_in_repo, repo_id, repo_type=None, **kw):
        dst = _root(repo_id, repo_type) / path_in_repo
        dst.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(path_or_fileobj, (str, Path)):
            shutil.copy2(path_or_fileobj, dst)
        else:
            data = path_or_fileobj if isinstance(path_or_fileobj, bytes) else path_or_fileobj.read()
            dst.write_bytes(data)
        _log("upload_file", repo_id=repo_id, path_in_repo=path_in_repo, repo_type=repo_type)

    def ref_call(name):
        def call(self, repo_id, *a, **kw):
            _log(name, repo_id=repo_id, tag=kw.get("tag", a[0] if a else None), branch=kw.get("branch"))

        return call

    for name, fn in {
        "create_repo": create_repo,
        "upload_folder": upload_folder,
        "upload_file": upload_file,
        "create_branch": ref_call("create_branch"),
        "create_tag": ref_call("create_tag"),
        "delete_tag": ref_call("delete_tag"),
    }.items():
        setattr(HfApi, name, fn)
        bound = getattr(HfApi(), name)
        for module in (huggingface_hub, hf_api, repocard):  # module-level aliases were bound at import
            if hasattr(module, name):
                setattr(module, name, bound)
    repocard.RepoCard.validate = lambda self, repo_type=None: None


if os.environ.get("FAKE_HUB_DIR"):
    install()
